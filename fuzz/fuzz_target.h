// The libFuzzer entry point every target in this folder defines. The same target source builds two
// ways: with clang -fsanitize=fuzzer (SPH_FUZZ=ON) as a fuzzer, and in any build with
// replay_main.cpp as a program that runs the committed corpus once (a regression test).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <iostream>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
// Called once before the first input (libFuzzer's optional hook; replay_main.cpp calls it too).
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv);

namespace sph::fuzz {

// A broken invariant: report and abort, which libFuzzer records as a crash with its input.
[[noreturn]] inline void violated(const char* what) {
  std::cerr << "fuzz invariant violated: " << what << std::endl;
  std::abort();
}

inline void require(bool condition, const char* what) {
  if (!condition) violated(what);
}

// libprotobuf logs every string field with invalid UTF-8 it refuses to parse; at thousands of
// inputs a second that drowns the fuzzer's own output. The refusal itself is what is tested.
void silence_protobuf_logging();

}  // namespace sph::fuzz
