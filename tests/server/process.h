// Test helpers: run the real binaries as child processes (tools/support/child_process.h).
// ServerProcess starts sph-server on ephemeral loopback ports and reads back the endpoints it
// prints; run_program runs sphctl (or any program) to completion and captures its standard output
// and standard error apart, with its exit code.
#pragma once

#include "child_process.h"

namespace sph::test {

using proc::ProgramResult;
using proc::run_program;
using proc::ServerProcess;

}  // namespace sph::test
