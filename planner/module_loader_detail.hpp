// symdock — the loader of the run-time modules (docs/architecture.md "The run-time modules"):
// libsymdock_ompl.so (the sampling stage's OMPL code), libsymdock_ipopt.so (the Ipopt adapter) and
// libsymdock_hdf5.so (the hdf5 export format's libhdf5 calls). Each module is a dlopen'ed file with
// one exported C-linkage function, loaded by the code that needs it on first use, so that a
// command loads only what it uses. Internal: not installed.
#pragma once

#include "problems/errors.hpp"

#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace symdock::module_detail {

/// A module file as dlopen'ed: the address of its one exported function, or why not.
struct LoadedModule {
  void* entry = nullptr;  ///< the exported function (dlsym), null when the module could not be loaded
  std::string path;       ///< the file loaded, or the one that failed
  /// When entry is null: one line, "the <what> module <path> cannot be loaded: <dlerror()> (searched
  /// <folders>)".
  std::string error;
};

/// The folders a module is looked for in, in order: the folder of the object that holds the core
/// (the executable, or the Python extension; symbolic links resolved: dladdr), the library folder
/// beside it (SYMDOCK_MODULE_RELDIR: ../lib/symdock from bin/ as installed and in the build tree),
/// then the run path (DT_RUNPATH, else DT_RPATH, $ORIGIN expanded) of that object: programs built
/// against an installed symdock get the installed modules' folder in their run path from
/// symdock::planner's link options. Never LD_LIBRARY_PATH nor the system's folders. Empty when the
/// core's object is unknown.
std::vector<std::filesystem::path> moduleFolders();

/// Loads the module `file` (e.g. "libsymdock_ompl.so") from the first of moduleFolders() that has
/// it (else the one it belongs in: the library folder for a program, the extension's own folder for
/// a shared object), dlopen(RTLD_LAZY | RTLD_LOCAL), and looks up `symbol`. `what` names the module
/// in the error ("OMPL"). Never throws; never unloads (a module stays mapped for the process). The
/// callers keep the result in a function-local static: one load per module and process, a failure
/// kept and not retried.
///
/// `preload`: system libraries the module depends on, dlopen'ed by soname (RTLD_LAZY | RTLD_LOCAL,
/// the system's library search) in that order before the module, each with its own dependencies
/// only. The dynamic loader looks each symbol relocation of a library up in the scope it is loaded
/// with, object by object; a library with many references to its own symbols (OpenBLAS's kernel
/// tables) loaded as a deep dependency of the module searches every library ahead of it in the
/// module's dependency list for each (docs/benchmarks.md "Start-up").
/// The module's dlopen then finds the preloaded library by its soname, already relocated. A
/// preload that fails is skipped: the module's own dlopen names what is missing.
LoadedModule loadModule(const char* file, const char* symbol, std::string_view what,
                        std::initializer_list<const char*> preload = {});

/// The error of a module whose interface version is not this core's: "the <what> module <path>
/// cannot be loaded: its interface version is <found>, this symdock needs <needed>".
std::string abiMismatch(std::string_view what, const std::string& path, int found, int needed);

/// A run-time module that cannot be loaded: exit 20 (kExitModule, docs/exit-codes.md); the
/// message is LoadedModule::error.
class ModuleError : public Error {
 public:
  explicit ModuleError(std::string_view message) : Error(kExitModule, message) {}
};

/// A C++ module (OMPL, Ipopt): its exported function returns a `const Api*` whose abi() must be
/// `abi`. `api` is null when it could not be loaded, and `error` says why (loadModule, abiMismatch).
template <class Api>
struct CxxModule {
  const Api* api = nullptr;
  std::string error;
};

template <class Api>
CxxModule<Api> loadCxxModule(const char* file, const char* symbol, std::string_view what, int abi,
                             std::initializer_list<const char*> preload = {}) {
  CxxModule<Api> m;
  const LoadedModule loaded = loadModule(file, symbol, what, preload);
  m.error = loaded.error;
  if (loaded.entry == nullptr) return m;
  const Api* api = reinterpret_cast<const Api* (*)()>(loaded.entry)();
  if (api == nullptr || api->abi() != abi) {
    m.error = abiMismatch(what, loaded.path, api ? api->abi() : 0, abi);
    return m;
  }
  m.api = api;
  return m;
}

}  // namespace symdock::module_detail
