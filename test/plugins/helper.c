/* helper.c - a library a plug-in links against, which allocates: the loader refuses the
 * plug-in for needing it (its constructors and calls are outside the import check). */
#include <stdlib.h>

void *helper_scratch(void);
void *helper_scratch(void)
{
	return malloc(64);
}
