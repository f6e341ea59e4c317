#include "handoff/hdf5_module_detail.hpp"

#include "planner/module_loader_detail.hpp"

namespace symdock::export_detail {

namespace {

Hdf5Module load() {
  const module_detail::LoadedModule loaded =
      module_detail::loadModule(SYMDOCK_HDF5_MODULE_FILE, SYMDOCK_HDF5_MODULE_SYMBOL, "HDF5");
  Hdf5Module m;
  m.path = loaded.path;
  m.error = loaded.error;
  if (loaded.entry == nullptr) return m;
  using ApiFn = const symdock_hdf5_api* (*)();
  const symdock_hdf5_api* api = reinterpret_cast<ApiFn>(loaded.entry)();
  if (api == nullptr || api->abi != SYMDOCK_HDF5_MODULE_ABI) {
    m.error = module_detail::abiMismatch("HDF5", m.path, api ? api->abi : 0, SYMDOCK_HDF5_MODULE_ABI);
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
