// SK-format documents: formats::ParseSkScene, then every parsed room and the whole document
// written back with a layout (WriteSkRoom / WriteSkScene re-serialise the input's fields), and
// the written rooms read back.
#include <string>
#include <vector>

#include "core/formats/sk_format.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hl;
  absl::StatusOr<formats::SkScene> scene =
      formats::ParseSkScene(fuzz::AsText(data, size), "f.json");
  if (!scene.ok()) return 0;
  std::vector<scene::RoomLayout> layouts;
  for (const auto& room : scene->rooms) {
    if (!room.ok()) continue;
    scene::RoomLayout layout = fuzz::LayoutOf(room->room);
    absl::StatusOr<std::string> written = formats::WriteSkRoom(room->source_json, layout);
    fuzz::Check(written.ok(), "a parsed room can be written");
    absl::StatusOr<std::string> again = formats::WriteSkRoom(room->source_json, layout);
    fuzz::Check(again.ok() && *again == *written, "the writer is deterministic");
    // The written room is SK text again (it may be rejected: poses moved out of the room).
    (void)formats::ParseSkRoom(*written, "written");
    layouts.push_back(std::move(layout));
  }
  // Two rooms with one id: the scene writer's duplicate-layout error path.
  (void)formats::WriteSkScene(*scene, layouts);
  return 0;
}
