/* The FMI 2.0 logger callback is variadic (printf-style), which stable Rust cannot define:
 * this shim formats the message and hands it, with the importer's componentEnvironment, to
 * harness_fmi2_log_message in Rust. */
#include <stdarg.h>
#include <stdio.h>

void harness_fmi2_log_message(void *environment, const char *instance, int status,
                              const char *category, const char *message);

void harness_fmi2_logger(void *environment, const char *instance, int status,
                         const char *category, const char *message, ...) {
    char text[2048];
    va_list args;
    if (message == NULL) {
        message = "";
    }
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    harness_fmi2_log_message(environment, instance, status, category, text);
}
