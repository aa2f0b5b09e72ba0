/* params.h - loading and checking the configuration from a key/value source.
 *
 * Each configuration struct has one table, beside its module (rig_param_table in rig.h,
 * ctl_param_table, loop_param_table, hw_sim_param_table, hw_socketcan_param_table), that names every field's key, unit,
 * default and permitted range; the same table serves the ROS node (whose source reads ROS
 * parameters), the command-line tools and the tests (whose source reads the YAML files under
 * config/ with libyaml). A value that is missing without a default, not a number, not finite
 * or out of range is an error that names the key. Start-up only.
 */
#ifndef MAGLEV_PARAMS_H
#define MAGLEV_PARAMS_H

#include "maglev/common.h"

/* Where values come from. get() returns 0 and the value, MAGLEV_ENOENT when the key is
 * absent, or MAGLEV_EINVAL when present but not a number (a list is not one). Keys are
 * '/'-separated paths relative to the source's root, for example "rig/levitating/turns". */
struct param_source {
	void *ctx;
	int (*get)(void *ctx, const char *key, double *out);
	/* Optional: a string value into buf; same return codes. */
	int (*get_str)(void *ctx, const char *key, char *buf, size_t buflen);
	/* Optional: a list of numbers, at most max of them into out[], their number in *n;
	 * MAGLEV_ENOENT when absent, MAGLEV_EINVAL when not a list or an element not a
	 * number (*n: that element's index, or -1 when not a list), MAGLEV_ERANGE when longer
	 * than max. */
	int (*get_list)(void *ctx, const char *key, double *out, int max, int *n);
};

/* What a field holds: a number, a whole number (int), a flag (bool: 0 or 1, or a YAML/ROS
 * boolean), or one of a list of names (an int, the name's index; a string in the source,
 * through get_str). A value of the wrong kind (a fraction for a whole number, a number
 * other than 0 or 1 for a flag, anything but one of the names for a name) is an error that
 * names the key. (A source may give a YAML/ROS boolean as the number 0 or 1.) */
enum param_type {
	PARAM_DOUBLE = 0,
	PARAM_INT = 1,
	PARAM_BOOL = 2,
	PARAM_ENUM = 3,
};

struct param_desc {
	const char *key;
	size_t offset;  /* of the field (of its type) in the target struct */
	double def;     /* NAN: required */
	double min, max;
	const char *unit; /* PARAM_ENUM: what one is, for messages ("a plant") */
	int type;       /* enum param_type */
	const char *const *names; /* PARAM_ENUM: the names, NULL-terminated; def, min, max:
				   * indices into it */
	int count;        /* a list (PARAM_LIST_ENTRY): its capacity, > 0; 0: a scalar */
	size_t count_offset; /* a list: of the int field that gets how many were given (0:
			      * none, every element def) */
};

/* The param_type of field f of struct type T, from its C type (a table's entries use it, so
 * that an entry's type is its field's: a bool written as a double would overwrite its
 * neighbours). */
#define PARAM_TYPE_OF(T, f) \
	_Generic(((T *)0)->f, double: PARAM_DOUBLE, int: PARAM_INT, bool: PARAM_BOOL)
/* One entry of a table for field f of struct type T. */
#define PARAM_ENTRY(key, T, f, def, min, max, unit) \
	{key, offsetof(T, f), def, min, max, unit, PARAM_TYPE_OF(T, f), NULL, 0, 0}
/* One entry for int field f of T that holds one of names (a NULL-terminated array of
 * string literals, an array: its size gives the range), def_index its default; what says
 * what one is ("a plant"). */
#define PARAM_ENUM_ENTRY(key, T, f, def_index, names, what)                          \
	{key, offsetof(T, f), def_index, 0, (double)(MAGLEV_ARRAY_SIZE(names) - 2), what, \
	 _Generic(((T *)0)->f, int: PARAM_ENUM), names, 0, 0}

/* A list of doubles in array field f of T (a list in YAML, a ROS parameter's array, or a
 * tool's --set KEY=[a,b,...]): at most the array's size, each element within min .. max,
 * every element def when absent (def NAN: required); how many were given goes into int
 * field n of T. Whether that many suits the rig (one per coil, one per sensor) is the
 * module's check. */
#define PARAM_LIST_ENTRY(key, T, f, n, def, min, max, unit)                                 \
	{key, offsetof(T, f), def, min, max, unit,                                           \
	 _Generic(((T *)0)->f[0], double: PARAM_DOUBLE), NULL,                               \
	 (int)(sizeof(((T *)0)->f) / sizeof(((T *)0)->f[0])),                                \
	 _Generic(((T *)0)->n, int: offsetof(T, n))}

/* The name of value v of an enum entry d, or "?" when outside it. */
const char *params_enum_name(const struct param_desc *d, int v);

/* The value of d's field in obj, whatever its type (tests, reports; a list: its first). */
double params_value(const struct param_desc *d, const void *obj);

struct param_table {
	const char *name;
	const struct param_desc *desc;
	size_t n;
};

/* Fill obj from src through table: defaults first, then the source, then range checks.
 * On error writes "key: reason" into err. */
int params_load(const struct param_table *table, void *obj, const struct param_source *src,
		char *err, size_t errlen);

/* A flat store of "path" -> scalar text, or -> a list of scalars, read from YAML files
 * (libyaml); implements struct param_source. Several files may be merged; a later one
 * overrides. A list's elements are entries "path[0]", "path[1]", ... of their own. */
#define PARAMS_STORE_MAX 512
#define PARAMS_LIST_MAX 32 /* elements of one list */
struct params_store {
	int n;
	char key[PARAMS_STORE_MAX][96];
	char val[PARAMS_STORE_MAX][64];
	int list_n[PARAMS_STORE_MAX]; /* -1: a scalar; else a list of that many elements */
};

void params_store_init(struct params_store *st);
/* Merge a YAML file's scalars under prefix ("" for none). */
int params_store_load_yaml(struct params_store *st, const char *path, const char *prefix,
			   char *err, size_t errlen);
/* Merge YAML text held in memory (used by the fuzz target and tests). */
int params_store_load_yaml_text(struct params_store *st, const char *text, size_t len,
				const char *prefix, char *err, size_t errlen);
/* Set key to one scalar, or to a list of n of them; MAGLEV_ERANGE when the store is full,
 * a value too long or the list longer than PARAMS_LIST_MAX. */
int params_store_set(struct params_store *st, const char *key, const char *val);
int params_store_set_list(struct params_store *st, const char *key, const char *const *vals,
			  int n);
/* As a tool's --set KEY=VALUE: "[a, b, ...]" (a flow list: no nesting, no empty element;
 * "[]" is an empty list) is a list, anything else a scalar. MAGLEV_EINVAL for a malformed
 * list. */
int params_store_set_text(struct params_store *st, const char *key, const char *text);
/* Whether key holds a list (its length), -1 when a scalar, MAGLEV_ENOENT when absent. */
int params_store_list_len(const struct params_store *st, const char *key);
struct param_source params_store_source(struct params_store *st);

/* The package's parameter files under config/, one per concern, as the launch files load
 * them: rig (electrics, magnets, mechanics), sensors, limits, controller, sim, can. */
#define PARAMS_PACKAGE_FILES 6
extern const char *const params_package_files[PARAMS_PACKAGE_FILES];

/* Load every one of them from dir/config into st. A key set by two of the files is an
 * error that names both (each parameter has one home). Start-up only. */
int params_store_load_package(struct params_store *st, const char *dir, char *err,
			      size_t errlen);

#endif
