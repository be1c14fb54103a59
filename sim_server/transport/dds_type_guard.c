/* See dds_type_guard.h for the Cyclone DDS 0.10 fault this closes and how. */
#define _GNU_SOURCE
#include "sim_server/transport/dds_type_guard.h"

#include <dlfcn.h>
#include <stdatomic.h>
#include <stddef.h>

#include "dds/dds.h"
#include "dds/ddsi/ddsi_xqos.h"
#include "dds/ddsi/ddsi_typelib.h"
#include "dds/ddsi/ddsi_typewrap.h"
#include "dds/ddsi/ddsi_xt_impl.h"
#include "dds/version.h"

/* The layout of struct xt_type read here is 0.10's; 11.0 has the upstream fix (header). */
#if DDS_VERSION_MAJOR != 0 || DDS_VERSION_MINOR != 10
#error "dds_type_guard.c is written for Cyclone DDS 0.10.x; 11.0 and later need no guard: remove it"
#endif

typedef dds_return_t (*validate_fn)(struct ddsi_domaingv*, const struct xt_type*);
typedef void (*unref_fn)(struct ddsi_domaingv*, struct ddsi_type*);

static void* next_symbol(const char* name) {
  /* RTLD_NEXT from the executable: the first definition after this one, libddsc's. */
  return dlsym(RTLD_NEXT, name);
}

/* A dependency that Cyclone failed to build is a NULL pointer where the kind needs a type.
 * A struct's base type may be NULL (no base). */
static bool has_missing_dependency(const struct xt_type* t) {
  switch (t->_d) {
    case DDS_XTypes_TK_ALIAS:
      return t->_u.alias.related_type == NULL;
    case DDS_XTypes_TK_STRUCTURE:
      for (uint32_t n = 0; n < t->_u.structure.members.length; n++)
        if (t->_u.structure.members.seq == NULL || t->_u.structure.members.seq[n].type == NULL) return true;
      return false;
    case DDS_XTypes_TK_UNION:
      if (t->_u.union_type.disc_type == NULL) return true;
      for (uint32_t n = 0; n < t->_u.union_type.members.length; n++)
        if (t->_u.union_type.members.seq == NULL || t->_u.union_type.members.seq[n].type == NULL) return true;
      return false;
    case DDS_XTypes_TK_SEQUENCE:
      return t->_u.seq.c.element_type == NULL;
    case DDS_XTypes_TK_ARRAY:
      return t->_u.array.c.element_type == NULL;
    case DDS_XTypes_TK_MAP:
      return t->_u.map.c.element_type == NULL || t->_u.map.key_type == NULL;
    default:
      return false;
  }
}

dds_return_t ddsi_xt_validate(struct ddsi_domaingv* gv, const struct xt_type* t) {
  static _Atomic(validate_fn) real;
  validate_fn f = atomic_load(&real);
  if (f == NULL) {
    f = (validate_fn)next_symbol("ddsi_xt_validate");
    atomic_store(&real, f);
  }
  if (t == NULL || has_missing_dependency(t)) return DDS_RETCODE_BAD_PARAMETER;
  return f ? f(gv, t) : DDS_RETCODE_UNSUPPORTED;
}

void ddsi_type_unref_locked(struct ddsi_domaingv* gv, struct ddsi_type* type) {
  static _Atomic(unref_fn) real;
  if (type == NULL) return; /* a dependency that was never built: nothing to release */
  unref_fn f = atomic_load(&real);
  if (f == NULL) {
    f = (unref_fn)next_symbol("ddsi_type_unref_locked");
    atomic_store(&real, f);
  }
  if (f) f(gv, type);
}

/* The type ddsi_xt_type_init_impl is building on this thread (it nests: building a type
 * builds its dependencies through ddsi_type_new, which calls it again). */
static _Thread_local struct xt_type* building;

typedef dds_return_t (*init_fn)(struct ddsi_domaingv*, struct xt_type*, const struct DDS_XTypes_TypeIdentifier*,
                                const struct DDS_XTypes_TypeObject*);
typedef void (*fini_fn)(struct ddsi_domaingv*, struct xt_type*, bool);

dds_return_t ddsi_xt_type_init_impl(struct ddsi_domaingv* gv, struct xt_type* xt,
                                    const struct DDS_XTypes_TypeIdentifier* ti, const struct DDS_XTypes_TypeObject* to) {
  static _Atomic(init_fn) real;
  init_fn f = atomic_load(&real);
  if (f == NULL) {
    f = (init_fn)next_symbol("ddsi_xt_type_init_impl");
    atomic_store(&real, f);
  }
  if (f == NULL) return DDS_RETCODE_UNSUPPORTED;
  struct xt_type* outer = building;
  building = xt;
  const dds_return_t ret = f(gv, xt, ti, to);
  building = outer;
  return ret;
}

/* When validation fails, 0.10's ddsi_xt_type_init_impl finalises the type including its type
 * identifier, and its caller (ddsi_type_new) then finalises the whole type again: the
 * identifier's heap parts (a plain collection's element identifier) are freed twice. As in
 * 11.0, the identifier is left to the caller: inside init_impl only the rest is released. */
void ddsi_xt_type_fini(struct ddsi_domaingv* gv, struct xt_type* xt, bool include_typeid) {
  static _Atomic(fini_fn) real;
  fini_fn f = atomic_load(&real);
  if (f == NULL) {
    f = (fini_fn)next_symbol("ddsi_xt_type_fini");
    atomic_store(&real, f);
  }
  if (f == NULL) return;
  f(gv, xt, include_typeid && xt != building);
}

bool tunesim_dds_type_guard_active(void) {
  /* What the dynamic linker resolves for everyone (libddsc's PLT included) must be ours, and
   * libddsc's own definition must exist behind it. */
  static const char* const names[] = {"ddsi_xt_validate", "ddsi_type_unref_locked", "ddsi_xt_type_init_impl",
                                      "ddsi_xt_type_fini"};
  void* const ours[] = {(void*)&ddsi_xt_validate, (void*)&ddsi_type_unref_locked, (void*)&ddsi_xt_type_init_impl,
                        (void*)&ddsi_xt_type_fini};
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
    if (dlsym(RTLD_DEFAULT, names[i]) != ours[i] || next_symbol(names[i]) == NULL) return false;
  return true;
}
