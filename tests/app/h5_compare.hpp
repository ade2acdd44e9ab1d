// SPDX-License-Identifier: MIT
// Every dataset of an HDF5 file, by path, as raw bytes of its native type (strings as their text): two files
// hold the same data exactly when these maps are equal, whatever their chunk layout. For the tests that
// compare a resumed run with an uninterrupted one byte for byte.
#pragma once

#include <hdf5.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/h5.hpp"

namespace gb::test {

inline std::map<std::string, std::string> h5_datasets(const std::filesystem::path& file) {
  auto f = core::h5::open_file(file);
  std::vector<std::string> paths;
  const auto visit = [](hid_t, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    if (info->type == H5O_TYPE_DATASET) static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  H5Ovisit2(f.get(), H5_INDEX_NAME, H5_ITER_INC, visit, &paths, H5O_INFO_BASIC);
  std::map<std::string, std::string> out;
  for (const auto& p : paths) {
    core::h5::Handle ds(H5Dopen2(f.get(), p.c_str(), H5P_DEFAULT), H5Dclose);
    core::h5::Handle type(H5Dget_type(ds.get()), H5Tclose);
    if (H5Tget_class(type.get()) == H5T_STRING) {
      out[p] = core::h5::read_string_dataset(f.get(), p);
      continue;
    }
    core::h5::Handle native(H5Tget_native_type(type.get(), H5T_DIR_ASCEND), H5Tclose);
    core::h5::Handle space(H5Dget_space(ds.get()), H5Sclose);
    const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
    std::string bytes(n * H5Tget_size(native.get()), '\0');
    if (n > 0) H5Dread(ds.get(), native.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    out[p] = std::move(bytes);
  }
  return out;
}

}  // namespace gb::test
