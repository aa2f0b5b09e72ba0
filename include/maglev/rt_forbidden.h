/* rt_forbidden.h - what code in the real-time cycle must not call: allocation, locks,
 * blocking waits, file and printing I/O. One list, read by the cycle's own symbol check
 * (test/tools/check_cycle_symbols.sh reads this file) and by the plug-in loader, which
 * refuses a shared object that imports any of them (app/plugin_load.h). Shell patterns:
 * '*' stands for any characters. (_FORTIFY_SOURCE's names of the printing calls are
 * listed too; formatting into a buffer, snprintf and its __snprintf_chk, is not I/O.)
 */
#ifndef MAGLEV_RT_FORBIDDEN_H
#define MAGLEV_RT_FORBIDDEN_H

#define MAGLEV_RT_FORBIDDEN                                                              \
	"malloc calloc realloc free aligned_alloc posix_memalign memalign valloc "       \
	"pthread_mutex_* pthread_cond_* pthread_rwlock_* pthread_spin_lock sem_wait "     \
	"sem_timedwait sem_clockwait "                                                    \
	"fopen fclose fread fwrite fflush fgets fputc printf fprintf vprintf vfprintf "   \
	"puts fputs putchar perror syslog vsyslog dprintf "                               \
	"usleep sleep nanosleep clock_nanosleep pause read write pread pwrite poll ppoll " \
	"select pselect epoll_wait open openat open64 close mmap munmap "                 \
	"__printf_chk __fprintf_chk __vprintf_chk __vfprintf_chk __dprintf_chk "          \
	"__syslog_chk __read_chk __open* "                                                \
	"_Znwm _Znam _ZdlPv _ZdaPv _ZdlPvm __cxa_allocate_exception"

#endif
