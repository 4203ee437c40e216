#include "core/render/scene_script.h"

#include <rapidjson/stringbuffer.h>
#include <rapidjson/writer.h>

#include <cmath>

namespace hl::render {
namespace {

using JsonWriter = rapidjson::Writer<rapidjson::StringBuffer>;

void String(JsonWriter& w, absl::string_view s) {
  w.String(s.data(), static_cast<rapidjson::SizeType>(s.size()));
}

void Triple(JsonWriter& w, double x, double y, double z) {
  w.StartArray();
  w.Double(x);
  w.Double(y);
  w.Double(z);
  w.EndArray();
}

// One furniture box: `bbox` in model space, posed by `scale` and `transform`.
void Box(JsonWriter& w, const scene::Object& object, absl::string_view label, int group,
         bool placed, const scene::Aabb3& bbox, const scene::Transform& transform) {
  const scene::Vec3 size = bbox.Size();
  const geometry::Obb footprint = scene::Footprint(bbox, object.scale, transform);
  const double bottom = transform.y + bbox.min.y * object.scale.y;
  const double height = size.y * object.scale.y;
  w.StartObject();
  w.Key("id");
  String(w, object.id);
  w.Key("model");
  String(w, object.model_id);
  w.Key("category");
  String(w, label);
  w.Key("group");
  w.Int(group);
  w.Key("placed");
  w.Bool(placed);
  w.Key("center");
  Triple(w, footprint.center.x, bottom + height / 2, footprint.center.z);
  w.Key("size");
  Triple(w, size.x * object.scale.x, height, size.z * object.scale.z);
  w.Key("theta");
  w.Double(transform.theta);
  w.EndObject();
}

// True when the input objects stand at two or more different places.
bool InputIsFurnished(const scene::Room& room) {
  const scene::Transform& first = room.objects.front().transform;
  for (const scene::Object& o : room.objects) {
    if (o.transform.x != first.x || o.transform.z != first.z) return true;
  }
  return false;
}

}  // namespace

std::string SceneScript(const SceneScriptInput& input) {
  const scene::Room& room = *input.room;
  const scene::RoomLayout& layout = *input.layout;
  const auto label = [&](size_t i) -> absl::string_view {
    return i < input.labels.size() ? absl::string_view(input.labels[i])
                                   : absl::string_view(room.objects[i].model_id);
  };
  rapidjson::StringBuffer buffer;
  JsonWriter w(buffer);
  w.SetMaxDecimalPlaces(4);
  w.StartObject();
  w.Key("stem");
  String(w, input.stem);
  w.Key("room");
  String(w, room.id);
  w.Key("file");
  String(w, input.file);
  w.Key("type");
  String(w, room.type);
  w.Key("height");
  w.Double(room.height);
  w.Key("floor");
  w.StartArray();
  for (const geometry::Vec2& p : room.shape.vertices()) {
    w.StartArray();
    w.Double(p.x);
    w.Double(p.z);
    w.EndArray();
  }
  w.EndArray();
  w.Key("openings");
  w.StartArray();
  for (const scene::Opening& o : room.openings) {
    w.StartObject();
    w.Key("id");
    String(w, o.id);
    w.Key("kind");
    w.String(o.kind == scene::OpeningKind::kDoor ? "door" : "window");
    w.Key("min");
    Triple(w, o.box.min.x, o.box.min.y, o.box.min.z);
    w.Key("max");
    Triple(w, o.box.max.x, o.box.max.y, o.box.max.z);
    w.EndObject();
  }
  w.EndArray();
  w.Key("after");
  w.StartArray();
  for (size_t i = 0; i < layout.objects.size() && i < room.objects.size(); ++i) {
    const scene::ObjectLayout& ol = layout.objects[i];
    Box(w, room.objects[i], label(i), ol.group_id, ol.placed, ol.local_bbox, ol.transform);
  }
  w.EndArray();
  if (!room.objects.empty() && InputIsFurnished(room)) {
    w.Key("before");
    w.StartArray();
    for (size_t i = 0; i < room.objects.size() && i < input.input_boxes.size(); ++i) {
      if (!input.input_boxes[i]) continue;
      Box(w, room.objects[i], label(i), -1, true, *input.input_boxes[i], room.objects[i].transform);
    }
    w.EndArray();
  }
  w.EndObject();
  return std::string("hlScene(") + buffer.GetString() + ");\n";
}

}  // namespace hl::render
