// SPDX-License-Identifier: MIT
// The granbench command line: parses argv, runs the subcommand, returns the exit status (app/cli.cpp lists
// them). Errors never escape: InputError and IoError become 2 with a message on stderr.
#pragma once

namespace gb::app {

int run_cli(int argc, char** argv);

}  // namespace gb::app
