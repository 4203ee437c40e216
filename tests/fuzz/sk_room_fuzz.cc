// One SK-format room object, as a client sends it in SubmitRoom.room.sk_json:
// formats::ParseSkRoom, then WriteSkRoom with a layout of the parsed room and with an empty one
// (the writer also takes rooms that failed to parse, for their rejected-room output).
#include <string>

#include "core/formats/sk_format.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hl;
  const absl::string_view text = fuzz::AsText(data, size);
  absl::StatusOr<scene::Room> room = formats::ParseSkRoom(text, "request 1");
  scene::RoomLayout empty;
  absl::StatusOr<std::string> unchanged = formats::WriteSkRoom(text, empty);
  if (!room.ok()) return 0;
  fuzz::Check(unchanged.ok(), "a parsed room can be written without a layout");
  absl::StatusOr<std::string> written = formats::WriteSkRoom(text, fuzz::LayoutOf(*room));
  fuzz::Check(written.ok(), "a parsed room can be written with its layout");
  (void)formats::ParseSkRoom(*written, "written");
  return 0;
}
