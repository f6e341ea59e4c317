// symdock — the run-time modules' loader (module_loader_detail.hpp).
#include "planner/module_loader_detail.hpp"

#include <fmt/format.h>

#include <dlfcn.h>
#include <elf.h>
#include <link.h>

#include <algorithm>
#include <system_error>

#ifndef SYMDOCK_MODULE_RELDIR
#error "SYMDOCK_MODULE_RELDIR: the modules' folder relative to the executables' (planner/CMakeLists.txt)"
#endif

namespace symdock::module_detail {

namespace {

namespace fs = std::filesystem;

/// How a preloaded system library is opened. RTLD_DEEPBIND puts the library's own dependency list
/// ahead of the global scope for its relocations: OpenBLAS's ~13,000 references to its own kernel
/// symbols are then found in the first objects searched, not after every library of the program
/// (docs/benchmarks.md "Start-up"). The preloads are C libraries that interpose nothing and rely
/// on no interposition but the C library's own; AddressSanitizer, whose allocator must interpose,
/// refuses RTLD_DEEPBIND, so the sanitizer builds open them in the global-first order.
#if defined(__SANITIZE_ADDRESS__)  // GCC's
#define SYMDOCK_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)  // Clang's
#define SYMDOCK_ASAN 1
#endif
#endif
#ifdef SYMDOCK_ASAN
constexpr int kPreloadMode = RTLD_LAZY | RTLD_LOCAL;
#else
constexpr int kPreloadMode = RTLD_LAZY | RTLD_LOCAL | RTLD_DEEPBIND;
#endif

/// A function of the core: its address tells which loaded object holds the core.
void anchor() {}

/// The loaded object (executable or shared object) that holds this code, or null.
const link_map* coreObject() {
  Dl_info info{};
  link_map* map = nullptr;
  if (dladdr1(reinterpret_cast<void*>(&anchor), &info, reinterpret_cast<void**>(&map), RTLD_DL_LINKMAP) == 0) {
    return nullptr;
  }
  return map;
}

/// Whether the core's object is the executable (whose link map has no name), not a shared object.
bool inProgram(const link_map* map) { return map != nullptr && (map->l_name == nullptr || map->l_name[0] == '\0'); }

/// The folder of the core's object, symbolic links resolved ("" when unknown). The executable's
/// link map has no name: its file is /proc/self/exe.
fs::path coreFolder(const link_map* map) {
  if (map == nullptr) return {};
  std::error_code ec;
  const fs::path file = inProgram(map) ? fs::path("/proc/self/exe") : fs::path(map->l_name);
  fs::path real = fs::canonical(file, ec);
  if (ec) real = fs::absolute(file, ec);
  return ec ? fs::path() : real.parent_path();
}

/// The run path of the core's object (DT_RUNPATH, else DT_RPATH), split at ':', with $ORIGIN
/// (or ${ORIGIN}) replaced by `origin`; empty entries (the current directory) are left out.
std::vector<fs::path> runPath(const link_map* map, const fs::path& origin) {
  std::vector<fs::path> out;
  if (map == nullptr || map->l_ld == nullptr) return out;
  ElfW(Addr) strtab = 0;
  const ElfW(Sxword) none = -1;
  ElfW(Sxword) rpath = none, runpath = none;
  for (const ElfW(Dyn)* d = map->l_ld; d->d_tag != DT_NULL; ++d) {
    if (d->d_tag == DT_STRTAB) strtab = d->d_un.d_ptr;
    if (d->d_tag == DT_RPATH) rpath = static_cast<ElfW(Sxword)>(d->d_un.d_val);
    if (d->d_tag == DT_RUNPATH) runpath = static_cast<ElfW(Sxword)>(d->d_un.d_val);
  }
  const ElfW(Sxword) entry = runpath != none ? runpath : rpath;
  if (strtab == 0 || entry == none) return out;
  // glibc relocates DT_STRTAB in place on most targets; where the dynamic section is read-only it
  // stays the link-time address, below the object's load address.
  if (strtab < map->l_addr) strtab += map->l_addr;
  const std::string list = reinterpret_cast<const char*>(strtab) + entry;
  std::size_t a = 0;
  while (a <= list.size()) {
    std::size_t b = list.find(':', a);
    if (b == std::string::npos) b = list.size();
    std::string dir = list.substr(a, b - a);
    for (const char* token : {"${ORIGIN}", "$ORIGIN"}) {
      for (std::size_t p = dir.find(token); p != std::string::npos; p = dir.find(token)) {
        dir.replace(p, std::char_traits<char>::length(token), origin.string());
      }
    }
    if (!dir.empty()) out.emplace_back(dir);
    a = b + 1;
  }
  return out;
}

}  // namespace

std::vector<fs::path> moduleFolders() {
  const link_map* map = coreObject();
  const fs::path origin = coreFolder(map);
  std::vector<fs::path> v;
  auto add = [&v](const fs::path& p) {
    const fs::path n = p.lexically_normal();
    if (!n.empty() && std::find(v.begin(), v.end(), n) == v.end()) v.push_back(n);
  };
  if (!origin.empty()) {
    add(origin);
    add(origin / SYMDOCK_MODULE_RELDIR);
  }
  for (const fs::path& p : runPath(map, origin)) add(p);
  return v;
}

LoadedModule loadModule(const char* file, const char* symbol, std::string_view what,
                        std::initializer_list<const char*> preload) {
  LoadedModule m;
  const std::vector<fs::path> dirs = moduleFolders();
  std::string searched;
  for (const fs::path& d : dirs) searched += (searched.empty() ? "" : ", ") + d.string();
  if (dirs.empty()) {
    m.path = file;
    m.error = fmt::format("the {} module {} cannot be loaded: the folder of the symdock code is unknown (dladdr)", what, m.path);
    return m;
  }
  // The first folder that has the module, else the one it belongs in: beside the executable's
  // folder for a program, beside the shared object (the Python extension) otherwise.
  fs::path path = (dirs.size() > 1 && inProgram(coreObject()) ? dirs[1] : dirs[0]) / file;
  for (const fs::path& d : dirs) {
    std::error_code ec;
    if (fs::exists(d / file, ec)) {
      path = d / file;
      break;
    }
  }
  m.path = path.string();
  for (const char* soname : preload) dlopen(soname, kPreloadMode);  // kept open, as the module
  dlerror();
  // RTLD_LAZY: the module's libraries bind their functions on first call, as a linked program's do;
  // RTLD_NOW would resolve every PLT slot of OMPL's, Ipopt's and MUMPS's libraries up front (7 % of
  // the instructions of a Table 1 plan). RTLD_LOCAL: their symbols stay out of the global scope.
  void* handle = dlopen(m.path.c_str(), RTLD_LAZY | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    m.error = fmt::format("the {} module {} cannot be loaded: {} (searched {})", what, m.path, why ? why : "dlopen failed", searched);
    return m;
  }
  void* entry = dlsym(handle, symbol);
  if (entry == nullptr) {
    const char* why = dlerror();
    m.error = fmt::format("the {} module {} cannot be loaded: {}", what, m.path, why ? why : fmt::format("no {}", symbol));
    return m;  // the handle stays open: a module is never unloaded
  }
  m.entry = entry;
  return m;
}

std::string abiMismatch(std::string_view what, const std::string& path, int found, int needed) {
  return fmt::format("the {} module {} cannot be loaded: its interface version is {}, this symdock needs {}", what, path, found,
                     needed);
}

}  // namespace symdock::module_detail
