# handoff: what symdock hands to others. The plan directory, the JSON reports of the commands, the
# sample table, limits, CRC-32 and SHA-256, the export formats' writers and readers, verification,
# and atomic output files. The public interface shows nlohmann::json and fmt; HDF5 (C and its
# high-level H5LT API), OpenSSL's libcrypto (EVP SHA-256) and yaml-cpp are used inside.
symdock_add_library(NAME handoff DEPS symdock::planner fmt::fmt nlohmann_json::nlohmann_json
                    PRIVATE hdf5::hdf5_hl HDF5::HDF5 OpenSSL::Crypto yaml-cpp)
