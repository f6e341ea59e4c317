#include "handoff/hdf5_module_detail.hpp"

#include <fmt/format.h>

#include <dlfcn.h>
#include <elf.h>
#include <link.h>

#include <algorithm>
#include <filesystem>
#include <system_error>

#ifndef SYMDOCK_HDF5_MODULE_RELDIR
#error "SYMDOCK_HDF5_MODULE_RELDIR: the module's folder relative to the executables' (handoff/CMakeLists.txt)"
#endif

namespace symdock::export_detail {

namespace {

namespace fs = std::filesystem;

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

/// The folder of the core's object, symbolic links resolved ("" when unknown). The executable's
/// link map has no name: its file is /proc/self/exe.
fs::path coreFolder(const link_map* map) {
  if (map == nullptr) return {};
  std::error_code ec;
  const fs::path file = map->l_name != nullptr && map->l_name[0] != '\0' ? fs::path(map->l_name) : fs::path("/proc/self/exe");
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

/// Where the module is looked for, in order (hdf5_module_detail.hpp).
std::vector<fs::path> folders() {
  const link_map* map = coreObject();
  const fs::path origin = coreFolder(map);
  std::vector<fs::path> v;
  auto add = [&v](const fs::path& p) {
    const fs::path n = p.lexically_normal();
    if (!n.empty() && std::find(v.begin(), v.end(), n) == v.end()) v.push_back(n);
  };
  if (!origin.empty()) {
    add(origin);
    add(origin / SYMDOCK_HDF5_MODULE_RELDIR);
  }
  for (const fs::path& p : runPath(map, origin)) add(p);
  return v;
}

Hdf5Module load() {
  Hdf5Module m;
  const std::vector<fs::path> dirs = folders();
  std::string searched;
  for (const fs::path& d : dirs) searched += (searched.empty() ? "" : ", ") + d.string();
  if (dirs.empty()) {
    m.path = SYMDOCK_HDF5_MODULE_FILE;
    m.error = fmt::format("the HDF5 module {} cannot be loaded: the folder of the symdock code is unknown (dladdr)", m.path);
    return m;
  }
  // The first folder that has the module, else the one it belongs in: beside the executable's
  // folder for a program, beside the shared object (the Python extension) otherwise.
  const link_map* map = coreObject();
  const bool program = map != nullptr && (map->l_name == nullptr || map->l_name[0] == '\0');
  fs::path file = (dirs.size() > 1 && program ? dirs[1] : dirs[0]) / SYMDOCK_HDF5_MODULE_FILE;
  for (const fs::path& d : dirs) {
    std::error_code ec;
    if (fs::exists(d / SYMDOCK_HDF5_MODULE_FILE, ec)) {
      file = d / SYMDOCK_HDF5_MODULE_FILE;
      break;
    }
  }
  m.path = file.string();
  dlerror();
  void* handle = dlopen(m.path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    m.error = fmt::format("the HDF5 module {} cannot be loaded: {} (searched {})", m.path, why ? why : "dlopen failed", searched);
    return m;
  }
  using ApiFn = const symdock_hdf5_api* (*)();
  auto fn = reinterpret_cast<ApiFn>(dlsym(handle, SYMDOCK_HDF5_MODULE_SYMBOL));
  if (fn == nullptr) {
    const char* why = dlerror();
    m.error = fmt::format("the HDF5 module {} cannot be loaded: {}", m.path, why ? why : "no " SYMDOCK_HDF5_MODULE_SYMBOL);
    return m;  // the handle stays open: a module is never unloaded
  }
  const symdock_hdf5_api* api = fn();
  if (api == nullptr || api->abi != SYMDOCK_HDF5_MODULE_ABI) {
    m.error = fmt::format("the HDF5 module {} cannot be loaded: its interface version is {}, this symdock needs {}", m.path,
                          api ? api->abi : 0, SYMDOCK_HDF5_MODULE_ABI);
    return m;
  }
  m.api = api;
  return m;
}

}  // namespace

const Hdf5Module& hdf5Module() {
  static const Hdf5Module module = load();  // initialised once, thread-safe (C++11 static initialisation)
  return module;
}

}  // namespace symdock::export_detail
