/* rt_forbidden.h - what code in the real-time cycle must not call: allocation, locks,
 * blocking waits, file and printing I/O. One list, read by the cycle's own symbol check
 * (test/tools/check_cycle_symbols.sh reads this file) and by the plug-in loader, which
 * refuses a shared object that imports any of them (app/plugin_load.h). Shell patterns:
 * '*' stands for any characters. (_FORTIFY_SOURCE's names of the printing calls are
 * listed too; formatting into a buffer, snprintf and its __snprintf_chk, is not I/O.)
 */
#ifndef MAGLEV_RT_FORBIDDEN_H
#define MAGLEV_RT_FORBIDDEN                                                              \
	/* allocation (C, glibc, C++) */                                                 \
	"malloc calloc realloc reallocarray free aligned_alloc posix_memalign memalign "  \
	"valloc pvalloc strdup strndup asprintf vasprintf getline getdelim "              \
	"__libc_malloc __libc_calloc __libc_realloc __libc_free __tls_get_addr "          \
	"_Znwm* _Znam* _ZdlPv* _ZdaPv* __cxa_allocate_exception "                         \
	/* locks and waits */                                                            \
	"pthread_mutex_* pthread_cond_* pthread_rwlock_* pthread_spin_lock pthread_join " \
	"pthread_create sem_wait sem_timedwait sem_clockwait mtx_lock mtx_timedlock "     \
	"cnd_wait cnd_timedwait thrd_create thrd_join thrd_sleep sched_yield "            \
	"usleep sleep nanosleep clock_nanosleep pause poll ppoll select pselect "         \
	"epoll_wait syscall "                                                             \
	/* file, printing and socket I/O */                                              \
	"fopen fopen64 fclose fread fwrite fwrite_unlocked fflush fgets fputc putc "      \
	"printf fprintf vprintf vfprintf puts fputs putchar perror syslog vsyslog "       \
	"dprintf read write pread pwrite open openat open64 openat64 creat creat64 "      \
	"close mmap munmap ioctl recv recvfrom recvmsg send sendto sendmsg "              \
	"__printf_chk __fprintf_chk __vprintf_chk __vfprintf_chk __dprintf_chk "          \
	"__syslog_chk __vsyslog_chk __fgets_chk __read_chk __open* "                      \
	/* the process, its scheduling, other code */                                    \
	"fork vfork system popen exec* dlopen dlsym dlclose sched_setscheduler "          \
	"sched_setparam sched_setaffinity pthread_setschedparam pthread_setaffinity_np "  \
	"setpriority mlock* munlock*"

#endif
