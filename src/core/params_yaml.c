/* params_yaml.c - a flat key/value store read from YAML files with libyaml, used as a
 * parameter source by the tools and tests (the ROS node reads ROS parameters instead).
 *
 * Mappings, scalars and flat sequences of scalars (lists, e.g. sim/deviation/sensor_gain:
 * [1, 1.02, ...]) are taken: nested mapping keys become '/'-separated paths
 * ("rig/levitating/turns"); a sequence inside a sequence or holding a mapping, aliases and
 * anchors are refused. Start-up only.
 */
#define _POSIX_C_SOURCE 200809L
#include "maglev/params.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml.h>

void params_store_init(struct params_store *st)
{
	memset(st, 0, sizeof(*st));
}

static int store_index(const struct params_store *st, const char *key)
{
	for (int i = 0; i < st->n; i++)
		if (strcmp(st->key[i], key) == 0)
			return i;
	return -1;
}

/* Key's entry (made when absent) holding val, a list of list_n (-1: a scalar). */
static int store_put(struct params_store *st, const char *key, const char *val, int list_n)
{
	int i;

	if (strlen(key) >= sizeof(st->key[0]) || strlen(val) >= sizeof(st->val[0]))
		return MAGLEV_ERANGE;
	i = store_index(st, key);
	if (i < 0) {
		if (st->n >= PARAMS_STORE_MAX)
			return MAGLEV_ERANGE;
		i = st->n++;
	}
	snprintf(st->key[i], sizeof(st->key[i]), "%s", key);
	snprintf(st->val[i], sizeof(st->val[i]), "%s", val);
	st->list_n[i] = list_n;
	return 0;
}

int params_store_set(struct params_store *st, const char *key, const char *val)
{
	return store_put(st, key, val, -1);
}

/* The key of element k of list key. */
static int element_key(char *buf, size_t len, const char *key, int k)
{
	int n = snprintf(buf, len, "%s[%d]", key, k);
	return n < 0 || (size_t)n >= len ? MAGLEV_ERANGE : 0;
}

int params_store_set_list(struct params_store *st, const char *key, const char *const *vals,
			  int n)
{
	char ek[sizeof(st->key[0])];
	int rc;

	if (n < 0 || n > PARAMS_LIST_MAX)
		return MAGLEV_ERANGE;
	for (int k = 0; k < n; k++)
		if ((rc = element_key(ek, sizeof(ek), key, k)) || (rc = store_put(st, ek, vals[k], -1)))
			return rc;
	return store_put(st, key, "", n);
}

int params_store_list_len(const struct params_store *st, const char *key)
{
	int i = store_index(st, key);
	return i < 0 ? MAGLEV_ENOENT : st->list_n[i];
}

int params_store_set_text(struct params_store *st, const char *key, const char *text)
{
	char buf[PARAMS_LIST_MAX * 64], *vals[PARAMS_LIST_MAX];
	int n = 0;
	size_t len = strlen(text);

	if (text[0] != '[')
		return params_store_set(st, key, text);
	if (len < 2 || text[len - 1] != ']' || len - 2 >= sizeof(buf))
		return MAGLEV_EINVAL;
	memcpy(buf, text + 1, len - 2);
	buf[len - 2] = '\0';
	char *p = buf;
	while (*p == ' ')
		p++;
	if (*p == '\0') /* "[]" */
		return params_store_set_list(st, key, NULL, 0);
	for (char *tok = p;; n++) {
		char *comma = strchr(tok, ',');
		if (comma)
			*comma = '\0';
		while (*tok == ' ')
			tok++;
		char *end = tok + strlen(tok);
		while (end > tok && end[-1] == ' ')
			*--end = '\0';
		if (!*tok || strpbrk(tok, "[]{}") || n >= PARAMS_LIST_MAX)
			return MAGLEV_EINVAL;
		vals[n] = tok;
		if (!comma)
			break;
		tok = comma + 1;
	}
	return params_store_set_list(st, key, (const char *const *)vals, n + 1);
}

static const char *store_find(const struct params_store *st, const char *key)
{
	int i = store_index(st, key);
	return i < 0 ? NULL : st->val[i];
}

/* A scalar's text as a number (true, false: 1, 0). */
static int scalar_number(const char *v, double *out)
{
	char *end;
	double d;

	if (strcmp(v, "true") == 0) {
		*out = 1.0;
		return 0;
	}
	if (strcmp(v, "false") == 0) {
		*out = 0.0;
		return 0;
	}
	errno = 0;
	d = strtod(v, &end);
	if (end == v || *end != '\0' || errno == ERANGE)
		return MAGLEV_EINVAL;
	*out = d;
	return 0;
}

static int store_get(void *ctx, const char *key, double *out)
{
	const struct params_store *st = ctx;
	int i = store_index(st, key);

	if (i < 0)
		return MAGLEV_ENOENT;
	if (st->list_n[i] >= 0)
		return MAGLEV_EINVAL; /* a list is not a number */
	return scalar_number(st->val[i], out);
}

static int store_get_list(void *ctx, const char *key, double *out, int max, int *n)
{
	const struct params_store *st = ctx;
	int i = store_index(st, key);
	char ek[sizeof(st->key[0])];

	*n = -1;
	if (i < 0)
		return MAGLEV_ENOENT;
	if (st->list_n[i] < 0)
		return MAGLEV_EINVAL;
	if (st->list_n[i] > max)
		return MAGLEV_ERANGE;
	for (int k = 0; k < st->list_n[i]; k++) {
		const char *v = element_key(ek, sizeof(ek), key, k) ? NULL : store_find(st, ek);
		if (!v || scalar_number(v, &out[k])) {
			*n = k;
			return MAGLEV_EINVAL;
		}
	}
	*n = st->list_n[i];
	return 0;
}

static int store_get_str(void *ctx, const char *key, char *buf, size_t buflen)
{
	const struct params_store *st = ctx;
	int i = store_index(st, key);
	const char *v = i < 0 ? NULL : st->val[i];

	if (!v)
		return MAGLEV_ENOENT;
	if (st->list_n[i] >= 0)
		return MAGLEV_EINVAL; /* a list is not a string */
	if (strlen(v) >= buflen)
		return MAGLEV_ERANGE;
	snprintf(buf, buflen, "%s", v);
	return 0;
}

struct param_source params_store_source(struct params_store *st)
{
	struct param_source s = {st, store_get, store_get_str, store_get_list};

	return s;
}

#define YAML_MAX_DEPTH 8

static int parse(struct params_store *st, yaml_parser_t *p, const char *prefix, char *err,
		 size_t errlen)
{
	char path[YAML_MAX_DEPTH + 1][96];
	bool have_key[YAML_MAX_DEPTH + 1];
	int depth = -1;
	int rc = 0;
	bool done = false;
	/* a list being read: its elements' texts */
	bool in_list = false;
	int list_n = 0;
	static char list_val[PARAMS_LIST_MAX][64]; /* start-up only: not reentrant */
	const char *list_ptr[PARAMS_LIST_MAX];

	/* a key given twice in this document is refused (the second would win unseen); one
	 * that was in the store before it (an overlay of another file) is not a repeat */
	const int n_before = st->n;

	memset(have_key, 0, sizeof(have_key));
	while (!done && rc == 0) {
		yaml_event_t ev;

		if (!yaml_parser_parse(p, &ev)) {
			snprintf(err, errlen, "YAML: %s at line %zu",
				 p->problem ? p->problem : "syntax error", p->problem_mark.line + 1);
			return MAGLEV_EINVAL;
		}
		switch (ev.type) {
		case YAML_STREAM_END_EVENT:
			done = true;
			break;
		case YAML_MAPPING_START_EVENT:
			if (in_list) {
				snprintf(err, errlen, "YAML: %s: a list holds numbers, not mappings "
					 "(line %zu)", path[depth], ev.start_mark.line + 1);
				rc = MAGLEV_EINVAL;
				break;
			}
			if (depth >= 0 && !have_key[depth]) {
				snprintf(err, errlen, "YAML: a mapping cannot be a key (line %zu)",
					 ev.start_mark.line + 1);
				rc = MAGLEV_EINVAL;
				break;
			}
			if (depth + 1 >= YAML_MAX_DEPTH) {
				snprintf(err, errlen, "YAML: nested too deeply (line %zu)",
					 ev.start_mark.line + 1);
				rc = MAGLEV_EINVAL;
				break;
			}
			depth++;
			have_key[depth] = false;
			break;
		case YAML_MAPPING_END_EVENT:
			depth--;
			if (depth >= 0)
				have_key[depth] = false; /* the mapping was that key's value */
			break;
		case YAML_SCALAR_EVENT: {
			const char *text = (const char *)ev.data.scalar.value;
			if (depth < 0) {
				snprintf(err, errlen, "YAML: the document must be a mapping");
				rc = MAGLEV_EINVAL;
				break;
			}
			if (in_list) {
				if (list_n >= PARAMS_LIST_MAX ||
				    strlen(text) >= sizeof(list_val[0])) {
					snprintf(err, errlen, "YAML: %s: more than %d values or one too "
						 "long (line %zu)", path[depth], PARAMS_LIST_MAX,
						 ev.start_mark.line + 1);
					rc = MAGLEV_ERANGE;
					break;
				}
				snprintf(list_val[list_n], sizeof(list_val[0]), "%s", text);
				list_ptr[list_n] = list_val[list_n];
				list_n++;
				break;
			}
			if (!have_key[depth]) {
				const char *base = depth == 0 ? prefix : path[depth - 1];
				int n;
				if (strpbrk(text, "/[]")) {
					snprintf(err, errlen, "YAML: key '%.64s' contains '/', '[' or ']'",
						 text);
					rc = MAGLEV_EINVAL;
					break;
				}
				n = snprintf(path[depth], sizeof(path[depth]), "%s%s%s", base,
					     base[0] ? "/" : "", text);
				if (n < 0 || (size_t)n >= sizeof(path[depth])) {
					snprintf(err, errlen, "YAML: key path too long at '%s'", text);
					rc = MAGLEV_ERANGE;
					break;
				}
				if (store_index(st, path[depth]) >= n_before) {
					snprintf(err, errlen, "YAML: %.96s: given twice (line %zu)",
						 path[depth], ev.start_mark.line + 1);
					rc = MAGLEV_EINVAL;
					break;
				}
				have_key[depth] = true;
			} else {
				if (params_store_set(st, path[depth], text) != 0) {
					snprintf(err, errlen, "YAML: %s: value too long or too many keys",
						 path[depth]);
					rc = MAGLEV_ERANGE;
					break;
				}
				have_key[depth] = false;
			}
			break;
		}
		case YAML_SEQUENCE_START_EVENT:
			if (depth < 0 || !have_key[depth] || in_list) {
				snprintf(err, errlen, "YAML: a list must be a key's value, of numbers "
					 "(line %zu)", ev.start_mark.line + 1);
				rc = MAGLEV_EINVAL;
				break;
			}
			in_list = true;
			list_n = 0;
			break;
		case YAML_SEQUENCE_END_EVENT:
			in_list = false;
			if (params_store_set_list(st, path[depth], list_ptr, list_n) != 0) {
				snprintf(err, errlen, "YAML: %s: too many keys", path[depth]);
				rc = MAGLEV_ERANGE;
				break;
			}
			have_key[depth] = false;
			break;
		case YAML_ALIAS_EVENT:
			snprintf(err, errlen, "YAML: aliases are not supported (line %zu)",
				 ev.start_mark.line + 1);
			rc = MAGLEV_EINVAL;
			break;
		default:
			break;
		}
		yaml_event_delete(&ev);
	}
	return rc;
}

int params_store_load_yaml_text(struct params_store *st, const char *text, size_t len,
				const char *prefix, char *err, size_t errlen)
{
	yaml_parser_t p;
	int rc;

	if (!yaml_parser_initialize(&p)) {
		snprintf(err, errlen, "YAML: cannot initialise the parser");
		return MAGLEV_ESYS;
	}
	yaml_parser_set_input_string(&p, (const unsigned char *)text, len);
	rc = parse(st, &p, prefix ? prefix : "", err, errlen);
	yaml_parser_delete(&p);
	return rc;
}

int params_store_load_yaml(struct params_store *st, const char *path, const char *prefix,
			   char *err, size_t errlen)
{
	yaml_parser_t p;
	FILE *f;
	int rc;

	/* a regular file only: a FIFO would block the start-up until someone writes it, a
	 * device would be read for ever (O_NONBLOCK lets the open of a FIFO return) */
	const int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
	struct stat sb;
	if (fd < 0) {
		snprintf(err, errlen, "%s: %s", path, strerror(errno));
		return MAGLEV_ENOENT;
	}
	if (fstat(fd, &sb) || !S_ISREG(sb.st_mode)) {
		close(fd);
		snprintf(err, errlen, "%s: not a regular file", path);
		return MAGLEV_EINVAL;
	}
	f = fdopen(fd, "rb");
	if (!f) {
		close(fd);
		snprintf(err, errlen, "%s: %s", path, strerror(errno));
		return MAGLEV_ESYS;
	}
	if (!yaml_parser_initialize(&p)) {
		fclose(f);
		snprintf(err, errlen, "YAML: cannot initialise the parser");
		return MAGLEV_ESYS;
	}
	yaml_parser_set_input_file(&p, f);
	rc = parse(st, &p, prefix ? prefix : "", err, errlen);
	if (rc) {
		size_t l = strlen(err);
		if (l + 4 < errlen)
			snprintf(err + l, errlen - l, " (%s)", path);
	}
	yaml_parser_delete(&p);
	fclose(f);
	return rc;
}

const char *const params_package_files[PARAMS_PACKAGE_FILES] = {
	"rig.yaml", "sensors.yaml", "limits.yaml", "controller.yaml", "sim.yaml", "can.yaml",
};

int params_store_load_package(struct params_store *st, const char *dir, char *err,
			      size_t errlen)
{
	static struct params_store one; /* start-up only: not reentrant */
	char path[1024];
	int owner[PARAMS_STORE_MAX];

	params_store_init(st);
	for (int f = 0; f < PARAMS_PACKAGE_FILES; f++) {
		snprintf(path, sizeof(path), "%s/config/%s", dir, params_package_files[f]);
		params_store_init(&one);
		int rc = params_store_load_yaml(&one, path, "", err, errlen);
		if (rc)
			return rc;
		for (int i = 0; i < one.n; i++) {
			for (int k = 0; k < st->n; k++)
				if (!strcmp(st->key[k], one.key[i]))
					return maglev_errf(err, errlen, MAGLEV_EINVAL,
							   "config/%s: %s is also in config/%s",
							   params_package_files[f], one.key[i],
							   params_package_files[owner[k]]);
			rc = store_put(st, one.key[i], one.val[i], one.list_n[i]);
			if (rc)
				return maglev_errf(err, errlen, rc, "config/%s: too many parameters",
						   params_package_files[f]);
			owner[st->n - 1] = f;
		}
	}
	return 0;
}
