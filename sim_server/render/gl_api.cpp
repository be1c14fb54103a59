#include "sim_server/render/gl_api.hpp"

#include <dlfcn.h>

#include <map>
#include <mutex>
#include <optional>

namespace tunesim {

Result<void> load_osmesa(const std::string& library_name, const OsMesaApi** api) {
  static std::mutex mutex;
  static std::map<std::string, OsMesaApi> loaded;  // by requested name
  static std::map<std::string, Error> failures;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = loaded.find(library_name); it != loaded.end()) {
    *api = &it->second;
    return {};
  }
  if (auto it = failures.find(library_name); it != failures.end()) return it->second;

  OsMesaApi a;
  std::string tried;
  const char* defaults[] = {"libOSMesa.so.8", "libOSMesa.so"};
  if (!library_name.empty()) {
    a.library = dlopen(library_name.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!a.library) tried = dlerror();
  } else {
    for (const char* name : defaults) {
      a.library = dlopen(name, RTLD_NOW | RTLD_LOCAL);
      if (a.library) break;
      tried += std::string(tried.empty() ? "" : "; ") + dlerror();
    }
  }
  const std::string shown = library_name.empty() ? std::string("libOSMesa") : library_name;
  std::optional<Error> error;
  if (!a.library) {
    error = Error{"OSMesa library not available (install libosmesa6): " + tried, "osmesa_library", shown, ""};
  } else {
    a.create_context_attribs = reinterpret_cast<decltype(a.create_context_attribs)>(
        dlsym(a.library, "OSMesaCreateContextAttribs"));
    a.make_current = reinterpret_cast<decltype(a.make_current)>(dlsym(a.library, "OSMesaMakeCurrent"));
    a.destroy_context =
        reinterpret_cast<decltype(a.destroy_context)>(dlsym(a.library, "OSMesaDestroyContext"));
    a.get_proc_address =
        reinterpret_cast<decltype(a.get_proc_address)>(dlsym(a.library, "OSMesaGetProcAddress"));
    if (!a.create_context_attribs || !a.make_current || !a.destroy_context || !a.get_proc_address)
      error = Error{"OSMesa library '" + shown +
                        "' lacks OSMesaCreateContextAttribs/MakeCurrent/DestroyContext/GetProcAddress (need Mesa >= 12)",
                    "osmesa_library", shown, "Mesa >= 12"};
  }
  if (error) {
    failures[library_name] = *error;
    return *error;
  }
  auto [it, inserted] = loaded.emplace(library_name, a);
  *api = &it->second;
  return {};
}

Result<void> load_gl_functions(const OsMesaApi& osmesa, GlApi* gl) {
  std::string missing;
#define TUNESIM_GL_LOAD(type, name)                                              \
  gl->name = reinterpret_cast<type>(osmesa.get_proc_address("gl" #name));        \
  if (!gl->name) missing += std::string(missing.empty() ? "" : ", ") + "gl" #name;
  TUNESIM_GL_FUNCTIONS(TUNESIM_GL_LOAD)
#undef TUNESIM_GL_LOAD
  if (!missing.empty()) return error("OpenGL functions missing from OSMesa: " + missing);
  return {};
}

}  // namespace tunesim
