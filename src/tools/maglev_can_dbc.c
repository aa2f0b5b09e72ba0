/* maglev_can_dbc.c - the CAN protocol's DBC file and message reference, written from the
 * one message table in the core (can_proto.c), so that candump, SavvyCAN or cantools can
 * decode a capture and the documentation cannot drift from the code.
 *
 *   maglev_can_dbc dbc|markdown            print it
 *   maglev_can_dbc dbc|markdown --check F  exit 1 (saying where) if F differs from it
 *
 * The package keeps the output as config/maglev.dbc and docs/can-messages.md; a CTest
 * checks both.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "maglev/proto/can_proto.h"

struct out {
	char *buf;
	size_t len, cap;
};

static void put(struct out *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void put(struct out *o, const char *fmt, ...)
{
	va_list ap;
	for (;;) {
		va_start(ap, fmt);
		int n = vsnprintf(o->buf + o->len, o->cap - o->len, fmt, ap);
		va_end(ap);
		if (n < 0)
			exit(2);
		if (o->len + (size_t)n < o->cap) {
			o->len += (size_t)n;
			return;
		}
		o->cap = 2 * o->cap + (size_t)n + 1024;
		o->buf = realloc(o->buf, o->cap);
		if (!o->buf)
			exit(2);
	}
}

static void signal_name(const struct can_message *m, const struct can_signal *s, int frame,
			char *name, size_t n)
{
	if (s->item >= 0)
		snprintf(name, n, "%s_%d_%s", m->item_name, frame * m->items_per_frame + s->item,
			 s->name);
	else
		snprintf(name, n, "%s", s->name);
}

/* an item beyond the rig's n_items is a spare: not in the DBC or the reference */
static int spare(const struct can_message *m, const struct can_signal *s, int frame)
{
	return s->item >= 0 && frame * m->items_per_frame + s->item >= m->n_items;
}

static void dbc(struct out *o)
{
	put(o, "VERSION \"maglev_bench 1\"\n\nNS_ :\n\tCM_\n\nBS_:\n\nBU_: HOST RIG\n\n");
	for (int k = 0; k < CANM_COUNT; k++) {
		const struct can_message *m = &can_messages[k];
		const char *tx = m->sender == CAN_FROM_HOST ? "HOST" : "RIG";
		const char *rx = m->sender == CAN_FROM_HOST ? "RIG" : "HOST";
		for (int f = 0; f < m->n_frames; f++) {
			char mname[64], sname[96];
			if (m->n_frames > 1)
				snprintf(mname, sizeof(mname), "%s_%d", m->name, f);
			else
				snprintf(mname, sizeof(mname), "%s", m->name);
			put(o, "BO_ %u %s: %u %s\n", (unsigned)(m->id + (uint32_t)f), mname, m->len, tx);
			for (int i = 0; i < m->n_signals; i++) {
				const struct can_signal *s = &m->signals[i];
				if (spare(m, s, f))
					continue;
				signal_name(m, s, f, sname, sizeof(sname));
				put(o, " SG_ %s : %u|%u@1%c (%.10g,0) [%.10g|%.10g] \"%s\" %s\n", sname,
				    s->start_bit, s->bits, s->is_signed ? '-' : '+', s->scale, s->min,
				    s->max, s->unit, rx);
			}
			put(o, "\n");
		}
	}
	for (int k = 0; k < CANM_COUNT; k++) {
		const struct can_message *m = &can_messages[k];
		for (int f = 0; f < m->n_frames; f++)
			put(o, "CM_ BO_ %u \"%s\";\n", (unsigned)(m->id + (uint32_t)f), m->comment);
	}
	/* the frame format, as Vector's tools and cantools read it (CAN FD frames: 14) */
	put(o, "BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\","
	       "\"reserved\",\"J1939PG\",\"reserved\",\"reserved\",\"reserved\",\"reserved\","
	       "\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\","
	       "\"StandardCAN_FD\",\"ExtendedCAN_FD\";\n");
	put(o, "BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN\";\n");
	for (int k = 0; k < CANM_COUNT; k++) {
		const struct can_message *m = &can_messages[k];
		for (int f = 0; m->fd && f < m->n_frames; f++)
			put(o, "BA_ \"VFrameFormat\" BO_ %u 14;\n", (unsigned)(m->id + (uint32_t)f));
	}
}

static void load_table(struct out *o);

static void markdown(struct out *o)
{
	put(o, "# CAN messages (generated)\n\n"
	       "Written by `maglev_can_dbc markdown` from the message table in "
	       "`src/proto/can_proto.c`;\n"
	       "a CTest checks that this file is up to date. The protocol around it: "
	       "[can-protocol.md](can-protocol.md).\n"
	       "Signals are little-endian (Intel); physical = raw x scale; signed ones are two's "
	       "complement.\n\n");
	for (int k = 0; k < CANM_COUNT; k++) {
		const struct can_message *m = &can_messages[k];
		put(o, "## %s: 0x%03X", m->name, (unsigned)m->id);
		if (m->n_frames > 1)
			put(o, "-0x%03X (%d frames)", (unsigned)(m->id + m->n_frames - 1),
			    m->n_frames);
		put(o, ", %d bytes%s, from the %s, layout %s\n\n%s", m->len, m->fd ? " (CAN FD)" : "",
		    m->sender == CAN_FROM_HOST ? "host" : "rig",
		    m->layouts == (CAN_IN_CLASSIC | CAN_IN_FD) ? "classic and fd"
		    : m->layouts == CAN_IN_FD		      ? "fd"
							      : "classic",
		    m->comment);
		if (m->per_cycle > 0)
			put(o, " (%g per exchange).", m->per_cycle);
		else
			put(o, " (%g Hz).", m->rate_hz);
		if (m->items_per_frame)
			put(o, " Frame f carries %s f * %d + i.", m->item_name, m->items_per_frame);
		put(o, "\n\n| signal | start bit | bits | signed | scale | range | unit |\n"
		       "|---|---|---|---|---|---|---|\n");
		for (int i = 0; i < m->n_signals; i++) {
			const struct can_signal *s = &m->signals[i];
			char name[96];
			if (s->item >= 0)
				snprintf(name, sizeof(name), "%s i = %d: %s", m->item_name, s->item,
					 s->name);
			else
				snprintf(name, sizeof(name), "%s", s->name);
			put(o, "| %s | %u | %u | %s | %.10g | %.10g .. %.10g | %s |\n", name,
			    s->start_bit, s->bits, s->is_signed ? "yes" : "no", s->scale, s->min,
			    s->max, s->unit);
		}
		put(o, "\n");
	}
	load_table(o);
}

/* the bus load of each layout at the loop's rates, with the exchange every 1, 2, 3, 5 cycles */
static void load_table(struct out *o)
{
	static const double rates_hz[] = {500, 1000, 2000, 5000, 10000};
	static const int dividers[] = {1, 2, 3, 5};

	put(o, "## Bus load\n\n"
	       "Fraction of the bus the traffic takes (`can_bus_load()`: worst-case bit stuffing, "
	       "classic at 1 Mbit/s, CAN FD at 1 Mbit/s arbitration and 5 Mbit/s data), by loop "
	       "rate and `can/exchange_divider` (one exchange every N cycles). The backend "
	       "refuses more than `can/max_bus_load` (70 %%) at start-up.\n\n"
	       "| loop rate | layout | every cycle | every 2nd | every 3rd | every 5th |\n"
	       "|---|---|---|---|---|---|\n");
	for (size_t r = 0; r < MAGLEV_ARRAY_SIZE(rates_hz); r++)
		for (int layout = CAN_LAYOUT_CLASSIC; layout <= CAN_LAYOUT_FD; layout++) {
			put(o, "| %g Hz | %s |", rates_hz[r], can_layout_name(layout));
			for (size_t d = 0; d < MAGLEV_ARRAY_SIZE(dividers); d++) {
				double l = can_bus_load(layout, rates_hz[r] / dividers[d], 1e6, 5e6);
				put(o, " %.1f %%%s |", 100 * l, l > 0.70 ? " (no)" : "");
			}
			put(o, "\n");
		}
	put(o, "\n");
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_can_dbc dbc|markdown [--check FILE]\n"
		"\n"
		"The CAN protocol's DBC file or message reference, written from the one message table\n"
		"(src/proto/can_proto.c) to standard output. The package keeps them as\n"
		"config/maglev.dbc and docs/can-messages.md.\n"
		"\n"
		"  dbc            the DBC file (candump, SavvyCAN, cantools)\n"
		"  markdown       the message reference, with the bus load table\n"
		"  --check FILE   print nothing; compare FILE with it instead: exit 1, naming the\n"
		"                 first line that differs, when it is not the same (default: print)\n"
		"  -h, --help     print this text and exit\n"
		"  --version      print the version and exit\n"
		"\n"
		"Exit status: 0 printed, or FILE matches; 1 FILE differs or cannot be read; 2 a usage\n"
		"error.\n");
}

int main(int argc, char **argv)
{
	enum { OPT_CHECK = CLI_OPT };
	static const struct option options[] = {
		{"check", required_argument, NULL, OPT_CHECK},
		CLI_STD_OPTIONS,
		{0},
	};
	struct cli cli = {.prog = "maglev_can_dbc", .usage = usage, .options = options};
	const char *format = NULL, *check = NULL;

	for (int o; (o = cli_next(&cli, argc, argv)) != -1;) {
		if (o == OPT_CHECK)
			check = optarg;
		else if (format)
			cli_usage_error(&cli, "one format only ('%s' is a second)", optarg);
		else if (strcmp(optarg, "dbc") && strcmp(optarg, "markdown"))
			cli_usage_error(&cli, "'%s' is not a format (dbc or markdown)", optarg);
		else
			format = optarg;
	}
	if (!format)
		cli_usage_error(&cli, "no format given (dbc or markdown)");
	struct out o = {malloc(4096), 0, 4096};
	if (!o.buf) {
		fprintf(stderr, "maglev_can_dbc: out of memory\n");
		return 1;
	}
	if (!strcmp(format, "dbc"))
		dbc(&o);
	else
		markdown(&o);
	if (check) {
		FILE *f = fopen(check, "rb");
		if (!f) {
			fprintf(stderr, "maglev_can_dbc: cannot read %s: %s\n", check, strerror(errno));
			free(o.buf);
			return 1;
		}
		char *b = malloc(o.len + 2);
		size_t n = b ? fread(b, 1, o.len + 1, f) : 0;
		fclose(f);
		if (!b || n != o.len || memcmp(b, o.buf, o.len)) {
			/* the first line that differs */
			size_t i = 0, line = 1;
			while (b && i < n && i < o.len && b[i] == o.buf[i])
				line += b[i++] == '\n';
			fprintf(stderr, "maglev_can_dbc: %s differs from the message table at line %zu; "
					"regenerate it with: maglev_can_dbc %s > %s\n",
				check, line, format, check);
			free(b);
			free(o.buf);
			return 1;
		}
		free(b);
		printf("%s matches the message table\n", check);
	} else {
		fwrite(o.buf, 1, o.len, stdout);
	}
	free(o.buf);
	return 0;
}
