// SPDX-License-Identifier: MIT
// The granbench command (app/cli.cpp).
#include <cstdio>
#include <cstdlib>

#include "app/cli.hpp"

int main(int argc, char** argv) {
  const int status = gb::app::run_cli(argc, argv);
  if (status == 2 || status == 3) {
    // A failed command has closed and removed its files while unwinding. HDF5's exit handler would close
    // again a file whose close failed (a full disk) and crashes doing so (HDF5 1.10, H5F__close_cb): skip it.
    std::fflush(nullptr);
    std::_Exit(status);
  }
  return status;
}
