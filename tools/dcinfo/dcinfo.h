/*
 * dcinfo.h - shared pieces of the dcinfo tool: the two output formats and
 * the number and name formatting they both use.
 */
#ifndef DCINFO_H
#define DCINFO_H

#include <stdio.h> /* FILE */

#include "decoupled.h" /* dc_plugin, descriptors */

/* Write the shortest decimal that reads back as exactly v (at most 9
 * significant digits) into buf. */
void dcinfo_format_float(char *buf, size_t size, float v);

/* The same for a double (at most 17 significant digits). */
void dcinfo_format_double(char *buf, size_t size, double v);

/* Print every shader of the plugin, human-readable. @return 0 on success. */
int dcinfo_print_text(FILE *out, const dc_plugin *plugin);

/* Print the plugin as one JSON object. @return 0 on success, non-zero when
 * the document could not be built or written (a message went to stderr). */
int dcinfo_print_json(FILE *out, const dc_plugin *plugin);

#endif /* DCINFO_H */
