#include <google/protobuf/stubs/logging.h>

#include "fuzz_target.h"

namespace sph::fuzz {

void silence_protobuf_logging() {
  google::protobuf::SetLogHandler(nullptr);
}

}  // namespace sph::fuzz

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  sph::fuzz::silence_protobuf_logging();
  return 0;
}
