/* Guard against foreign XTypes types that crash Debian's Cyclone DDS 0.10.2.
 *
 * The fault (Cyclone 0.10.x, src/core/ddsi/src/ddsi_typewrap.c): when Cyclone builds its wrapper
 * of a remote type (ddsi_xt_type_init_impl for a type identifier, ddsi_xt_type_add_typeobj for a
 * type object from a type-lookup reply), it registers each dependency (struct member, alias
 * target, collection element, map key, union discriminator and members) with
 * ddsi_type_register_dep and ignores the result. A dependency Cyclone cannot build, such as a
 * member of kind TK_UINT8 or TK_INT8 (XTypes 1.3 kinds that 0.10 lacks; PyPI cyclonedds 11 emits
 * them for `types.uint8` / `types.int8`), is left as a NULL pointer; ddsi_xt_validate then
 * dereferences it (and ddsi_xt_type_fini would unreference it): SIGSEGV on Cyclone's receive
 * thread, so any participant on the domain can kill the process. Upstream issue 1554, fixed by
 * "Add error handling for deps in type wrapper initialization" (commit 81782286c, PR 1557),
 * first released in Cyclone DDS 11.0.0; no 0.10.x release (up to 0.10.5) has it.
 *
 * A second fault on the same path: when validation fails inside ddsi_xt_type_init_impl, 0.10
 * finalises the type including its identifier and ddsi_type_new then finalises it again, so a
 * plain collection's element identifier is freed twice (abort in free()).
 *
 * The guard: this object defines four functions that libddsc exports and calls through its own
 * PLT, and the executable exports them (-Wl,--export-dynamic-symbol, tunesim_transport's link
 * options), so the dynamic linker binds libddsc's calls to them; each calls libddsc's own
 * definition (dlsym RTLD_NEXT):
 *   ddsi_xt_validate        refuses (DDS_RETCODE_BAD_PARAMETER) a type with a missing
 *                           dependency before Cyclone's validator walks it;
 *   ddsi_type_unref_locked  ignores NULL, so Cyclone's error path (release the type's
 *                           dependencies, discard it) runs as it does in 11.0;
 *   ddsi_xt_type_init_impl  notes which type this thread is building;
 *   ddsi_xt_type_fini       inside that build, leaves the identifier to ddsi_type_new (11.0's
 *                           behaviour), so it is freed once.
 * The foreign type then stays unresolved and never matches; Cyclone logs "invalid type object".
 * tunesim_dds_type_guard_active() checks that the interposition is in effect (DdsBus refuses to
 * start otherwise). Tested by ctest -R dds_hostile_type (a real second participant).
 */
#pragma once
#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* True when libddsc's calls reach this guard (the symbols are exported and interpose). */
bool tunesim_dds_type_guard_active(void);

#ifdef __cplusplus
}
#endif
