// 3D-FUTURE model_info.json (both forms): formats::ParseFrontModelInfo.
#include "core/formats/front_house.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)hl::formats::ParseFrontModelInfo(hl::fuzz::AsText(data, size), "model_info.json");
  return 0;
}
