// 3D-FRONT houses: formats::ParseFrontHouse, with and without a model_info. An input with a line
// "%%%" is a house, then a model_info.json (ParseFrontModelInfo).
#include "core/formats/front_house.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hl;
  const std::vector<absl::string_view> parts = fuzz::SplitRecords(fuzz::AsText(data, size));
  absl::StatusOr<formats::FrontModelInfo> info;
  if (parts.size() > 1) info = formats::ParseFrontModelInfo(parts[1], "model_info.json");
  (void)formats::ParseFrontHouse(parts[0], "house.json", info.ok() ? &*info : nullptr);
  return 0;
}
