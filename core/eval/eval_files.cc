#include "core/eval/eval_files.h"

#ifndef RAPIDJSON_HAS_STDSTRING
#define RAPIDJSON_HAS_STDSTRING 1
#endif

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/base/status_macros.h"
#include "core/formats/dataset_reader.h"
#include "core/formats/sk_format.h"
#include "rapidjson/document.h"
#include "rapidjson/stringbuffer.h"
#include "rapidjson/writer.h"

namespace hl::eval {
namespace {

namespace fs = std::filesystem;

std::optional<scene::Aabb3> ReadBox(const rapidjson::Value& v) {
  if (!v.IsObject() || !v.HasMember("min") || !v.HasMember("max")) return std::nullopt;
  const auto& mn = v["min"];
  const auto& mx = v["max"];
  if (!mn.IsArray() || !mx.IsArray() || mn.Size() != 3 || mx.Size() != 3) return std::nullopt;
  for (int i = 0; i < 3; ++i) {
    if (!mn[i].IsNumber() || !mx[i].IsNumber()) return std::nullopt;
  }
  return scene::Aabb3{{mn[0].GetDouble(), mn[1].GetDouble(), mn[2].GetDouble()},
                      {mx[0].GetDouble(), mx[1].GetDouble(), mx[2].GetDouble()}};
}

}  // namespace

absl::StatusOr<std::vector<scene::RoomLayout>> ParseSkLayouts(absl::string_view json_text,
                                                              absl::string_view name) {
  absl::StatusOr<formats::SkScene> scene = formats::ParseSkScene(json_text, name);
  if (!scene.ok()) return scene.status();
  rapidjson::Document doc;
  doc.Parse<rapidjson::kParseFullPrecisionFlag | rapidjson::kParseNanAndInfFlag>(json_text.data(),
                                                                                 json_text.size());
  if (doc.HasParseError() || !doc.IsObject() || !doc.HasMember("rooms") ||
      !doc["rooms"].IsArray()) {
    return absl::InvalidArgumentError(absl::StrCat("file '", name, "': not an SK document"));
  }
  const auto& rooms = doc["rooms"];
  std::vector<scene::RoomLayout> layouts;
  for (rapidjson::SizeType r = 0; r < rooms.Size() && r < scene->rooms.size(); ++r) {
    if (!scene->rooms[r].ok()) continue;
    const scene::Room& room = scene->rooms[r]->room;
    scene::RoomLayout layout;
    layout.room_id = room.id;
    const auto& obj_list = rooms[r].HasMember("objList") ? rooms[r]["objList"] : rooms[r];
    for (const scene::Object& o : room.objects) {
      scene::ObjectLayout ol;
      ol.object_id = o.id;
      ol.transform = o.transform;
      ol.local_bbox = o.local_bbox.value_or(scene::Aabb3{});
      // A scene without hyperlayout's flags (a ground-truth scene) has every object in the room.
      ol.placed = true;
      if (obj_list.IsArray()) {
        for (const auto& e : obj_list.GetArray()) {
          if (!e.IsObject() || !e.HasMember("id") || !e["id"].IsString() ||
              o.id != e["id"].GetString()) {
            continue;
          }
          if (e.HasMember("placed") && e["placed"].IsBool()) ol.placed = e["placed"].GetBool();
          if (e.HasMember("groupId") && e["groupId"].IsInt()) ol.group_id = e["groupId"].GetInt();
          if (e.HasMember("parentId") && e["parentId"].IsString())
            ol.parent_id = e["parentId"].GetString();
          if (e.HasMember("localBbox")) {
            if (auto box = ReadBox(e["localBbox"])) ol.local_bbox = *box;
          }
          break;
        }
      }
      layout.objects.push_back(std::move(ol));
    }
    layouts.push_back(std::move(layout));
  }
  return layouts;
}

absl::StatusOr<EvalReport> EvaluateFiles(const std::string& input, const std::string& output_dir,
                                         const scene::ModelCatalog* catalog,
                                         const EvalOptions& options, base::Env* env) {
  HL_ASSIGN_OR_RETURN(std::unique_ptr<formats::DatasetReader> inputs,
                      formats::DatasetReader::Open(input, env));
  EvalReport report;
  while (std::optional<formats::DatasetItem> item = inputs->Next()) {
    const std::string& file = item->file;
    const absl::StatusOr<formats::SkScene>& in = item->scene;
    if (!in.ok()) {
      report.errors.push_back(std::string(in.status().message()));
      continue;
    }
    const std::string out_path = (fs::path(output_dir) / "layouts" / file).string();
    absl::StatusOr<formats::SkScene> out_scene = formats::ReadSkFile(out_path, env);
    std::vector<scene::RoomLayout> layouts;
    if (out_scene.ok()) {
      absl::StatusOr<std::vector<scene::RoomLayout>> parsed =
          ParseSkLayouts(out_scene->source_json, file);
      if (parsed.ok()) layouts = *std::move(parsed);
    }
    for (const auto& room_or : in->rooms) {
      if (!room_or.ok()) {
        report.errors.push_back(std::string(room_or.status().message()));
        continue;
      }
      const scene::Room& room = room_or->room;
      const scene::RoomLayout* layout = nullptr;
      for (const auto& l : layouts) {
        if (l.room_id == room.id) layout = &l;
      }
      if (layout == nullptr) {
        report.errors.push_back(
            absl::StrFormat("file '%s': room '%s': no layout in %s", file, room.id, out_path));
        continue;
      }
      // Match the layout's objects to the input's by id.
      scene::RoomLayout ordered;
      ordered.room_id = room.id;
      for (const scene::Object& o : room.objects) {
        if (catalog == nullptr || catalog->Find(o.model_id) == nullptr) {
          report.objects_without_box += o.local_bbox ? 0 : 1;
          report.objects_without_category += o.category.empty() ? 1 : 0;
        }
        scene::ObjectLayout ol;
        ol.object_id = o.id;
        for (const auto& x : layout->objects) {
          if (x.object_id == o.id) ol = x;
        }
        ordered.objects.push_back(std::move(ol));
      }
      report.rooms.push_back(EvaluateRoom(room, ordered, catalog, options));
    }
  }
  report.total = Summarize(report.rooms);
  return report;
}

std::string ReportJson(const EvalReport& report) {
  rapidjson::StringBuffer buffer;
  rapidjson::Writer<rapidjson::StringBuffer> w(buffer);
  const TotalMetrics& t = report.total;
  w.StartObject();
  w.Key("total");
  w.StartObject();
  w.Key("rooms");
  w.Int(t.rooms);
  w.Key("furniture");
  w.Int(t.furniture);
  w.Key("placed");
  w.Double(t.placed);
  w.Key("oob");
  w.Double(t.oob);
  w.Key("col_obj");
  w.Double(t.col_obj);
  w.Key("col_scene");
  w.Double(t.col_scene);
  w.Key("col_scene_between_groups");
  w.Double(t.col_scene_between_groups);
  w.Key("col_scene_siblings");
  w.Double(t.col_scene_siblings);
  w.Key("col_scene_parent_child");
  w.Double(t.col_scene_parent_child);
  w.Key("door_block");
  w.Double(t.door_block);
  w.Key("win_block");
  w.Double(t.win_block);
  w.Key("walkable");
  w.Double(t.walkable);
  w.Key("door_reach");
  w.Double(t.door_reach);
  w.EndObject();
  w.Key("rooms");
  w.StartArray();
  for (const RoomMetrics& r : report.rooms) {
    w.StartObject();
    w.Key("room");
    w.String(r.room_id);
    w.Key("furniture");
    w.Int(r.furniture);
    w.Key("placed");
    w.Int(r.placed);
    w.Key("oob");
    w.Int(r.oob);
    w.Key("col_objects");
    w.Int(r.col_objects);
    w.Key("col_between_groups");
    w.Int(r.col_between_groups);
    w.Key("col_siblings");
    w.Int(r.col_siblings);
    w.Key("col_parent_child");
    w.Int(r.col_parent_child);
    w.Key("doors");
    w.Int(r.doors);
    w.Key("doors_blocked");
    w.Int(r.doors_blocked);
    w.Key("doors_reached");
    w.Int(r.doors_reached);
    w.Key("win_block");
    w.Int(r.win_block);
    w.Key("walkable");
    w.Double(r.walkable);
    w.EndObject();
  }
  w.EndArray();
  w.Key("errors");
  w.StartArray();
  for (const std::string& e : report.errors) w.String(e);
  w.EndArray();
  w.EndObject();
  return std::string(buffer.GetString(), buffer.GetSize());
}

std::string ReportText(const EvalReport& report) {
  std::string s =
      absl::StrFormat("%-28s %5s %5s %4s %4s %4s %4s %4s %5s %5s %8s\n", "room", "furn", "placd",
                      "oob", "colG", "colS", "colP", "door", "win", "reach", "walkable");
  for (const RoomMetrics& r : report.rooms) {
    absl::StrAppendFormat(&s, "%-28s %5d %5d %4d %4d %4d %4d %4d %5d %2d/%-2d %8.3f\n", r.room_id,
                          r.furniture, r.placed, r.oob, r.col_between_groups, r.col_siblings,
                          r.col_parent_child, r.doors_blocked, r.win_block, r.doors_reached,
                          r.doors, r.walkable);
  }
  const TotalMetrics& t = report.total;
  absl::StrAppendFormat(
      &s,
      "total: rooms %d, placed %.4f, oob %.4f, col_obj %.4f, col_scene %.4f (between groups "
      "%.4f, siblings %.4f, parent-child %.4f), door_block %.4f, win_block %.4f, walkable "
      "%.4f, door_reach %.4f\n",
      t.rooms, t.placed, t.oob, t.col_obj, t.col_scene, t.col_scene_between_groups,
      t.col_scene_siblings, t.col_scene_parent_child, t.door_block, t.win_block, t.walkable,
      t.door_reach);
  for (const std::string& e : report.errors) absl::StrAppend(&s, "error: ", e, "\n");
  return s;
}

}  // namespace hl::eval
