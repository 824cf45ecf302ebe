/* strapcal — firmware identification (UDS DID F195). */
#ifndef SC_VERSION_H
#define SC_VERSION_H

#ifdef __cplusplus
extern "C" {
#endif

#define SC_FW_VERSION_MAJOR 0
#define SC_FW_VERSION_MINOR 1
#define SC_FW_VERSION_PATCH 0

/* "strapcal-fw 0.1.0", static storage. */
const char *sc_fw_version(void);

#ifdef __cplusplus
}
#endif

#endif /* SC_VERSION_H */
