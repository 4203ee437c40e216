// Writes the fuzz targets' seed inputs from the project's own synthetic data (core/corpus rooms and
// catalog, WriteSkDocument, hand-written priors and records):
//   hl_fuzz_seeds --write-seeds tests/fuzz/corpus
// Deterministic: the same build writes the same bytes. The 3D-FRONT seeds are written by hand
// (tests/fuzz/corpus/front_house_fuzz/), as are the inputs that once crashed a reader.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "codec/codec.h"
#include "coordinator/room_intake.h"
#include "coordinator/scheduler.h"
#include "core/corpus/corpus.h"
#include "core/formats/catalog_json.h"
#include "core/formats/sk_format.h"
#include "store/record_convert.h"

namespace {

namespace fs = std::filesystem;
namespace v1 = ::hyperlayout::v1;
using namespace hl;

fs::path g_root;
int g_written = 0;

void Write(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = g_root / target;
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary);
  out << bytes;
  if (!out.flush()) {
    std::fprintf(stderr, "cannot write %s\n", (dir / name).c_str());
    std::exit(1);
  }
  ++g_written;
}

void JsonSeeds(const corpus::Corpus& c) {
  // SK documents of one, two and three rooms; then every room alone.
  std::vector<std::string> docs;
  for (size_t n = 1, at = 0; n <= 3 && at + n <= c.rooms.size(); at += n, ++n) {
    std::vector<scene::Room> rooms(c.rooms.begin() + at, c.rooms.begin() + at + n);
    docs.push_back(formats::WriteSkDocument(rooms, c.catalog, "fuzz seed"));
    Write("sk_scene_fuzz", absl::StrCat("corpus_", n, "_rooms.json"), docs.back());
  }
  int room_seed = 0;
  for (const std::string& doc : docs) {
    absl::StatusOr<formats::SkScene> scene = formats::ParseSkScene(doc, "seed.json");
    if (!scene.ok()) continue;
    for (const auto& room : scene->rooms) {
      if (room.ok())
        Write("sk_room_fuzz", absl::StrCat("room_", room_seed++, ".json"), room->source_json);
    }
  }
  // A catalog of the models the first rooms use, plus entries that exercise tier and dominant.
  scene::ModelCatalog some;
  for (size_t r = 0; r < 2 && r < c.rooms.size(); ++r) {
    for (const auto& o : c.rooms[r].objects) {
      if (const scene::Model* m = c.catalog.Find(o.model_id)) some.Add(*m);
    }
  }
  Write("catalog_fuzz", "corpus_models.json", formats::WriteModelCatalog(some));
  Write(
      "catalog_fuzz", "tiers.json",
      R"({"1": {"category": "Bed", "bbox": {"min": [-1, 0, -1], "max": [1, 0.5, 1]}},)"
      R"( "2": {"category": "Rug", "bbox": {"min": [-1, 0, -1], "max": [1, 0.01, 1]}, "tier": "rug"},)"
      R"( "3": {"category": "Lamp", "bbox": {"min": [-0.1, 0, -0.1], "max": [0.1, 0.4, 0.1]},)"
      R"( "tier": "surface", "dominant": false}, "4": {"category": "Desk", "bbox": {"min": [0, 0]}},)"
      R"( "5": {"category": 3, "bbox": {"min": [1, 0, 0], "max": [0, 1, 1]}, "tier": "sky"}})");
  // Reference priors: files separated by "%%%" lines, each "name\ncontent".
  Write("reference_priors_fuzz", "folder.txt",
        "d-1.json\n{\"s1\": [[0, 0, 1, 0], [1, 2, 3], [0, NaN, 0, 0], [0.5, 0, 2, 3.0]],"
        " \"s2\": [[1, 0, 0, 1.5]], \"s-3\": \"oops\"}\n%%%\n"
        "d-1-s1.json\n[[0, 1], [5], [1], []]\n%%%\n"
        "zz-unknown.json\n[[0]]\n%%%\n"
        "broken.json\n{\"a\": [[0, 0\n%%%\n"
        "hyper/d-1-s1_s2.json\n[{\"s1\": [0, 1], \"s2\": [0]}, {\"s2\": [0], \"s1\": [1, 0]},"
        " {\"s1\": [0], \"s2\": [0]}, {\"s9\": [0]}, {\"s1\": [0, 1], \"s2\": [4]}]");
  Write(
      "reference_priors_fuzz", "pairwise.txt",
      "104.json\n{\"7\": [[0.1, 0, 0.8, 3.14159], [-0.5, 0, 0.7, 3.0]], \"9\": [[1, 0, 0, 1.57]]}"
      "\n%%%\n104-7.json\n[[0], [1], [0, 1]]\n%%%\nhyper/104-7_9.json\n[{\"7\": [0], \"9\": [0]}]");
}

void ProtoSeeds(const corpus::Corpus& c) {
  std::vector<v1::SubmitRoom> rooms;
  const std::string doc = formats::WriteSkDocument(
      std::vector<scene::Room>(c.rooms.begin(), c.rooms.begin() + 3), c.catalog, "fuzz seed");
  absl::StatusOr<formats::SkScene> scene = formats::ParseSkScene(doc, "seed.json");
  for (const auto& room : scene->rooms) {
    coordinator::FillSubmitRoom("seed.json", *room, /*with_sk_json=*/true, &rooms.emplace_back());
  }
  // Submissions: a structured room, one given as SK text only, a batch of all three.
  {
    v1::SubmitJobRequest r;
    *r.mutable_room() = rooms[0];
    r.mutable_room()->mutable_room()->clear_sk_json();
    Write("submit_room_fuzz", "structured.pb", r.SerializeAsString());
    v1::SubmitJobRequest sk;
    sk.mutable_room()->set_file("seed.json");
    sk.mutable_room()->mutable_room()->set_id(rooms[1].room().id());
    sk.mutable_room()->mutable_room()->set_sk_json(rooms[1].room().sk_json());
    Write("submit_room_fuzz", "sk_only.pb", sk.SerializeAsString());
    v1::SubmitJobRequest batch;
    for (const auto& room : rooms) *batch.mutable_rooms()->add_rooms() = room;
    Write("submit_room_fuzz", "batch.pb", batch.SerializeAsString());
    v1::SubmitJobRequest options;
    options.mutable_options()->set_seed(3);
    Write("submit_room_fuzz", "options.pb", options.SerializeAsString());
  }
  // A worker's stream: a welcome, a shard of the rooms and a hyper task.
  std::vector<coordinator::EncodedRoom> encoded;
  for (auto room : rooms) encoded.push_back(coordinator::EncodeRoom(&room));
  {
    v1::CoordinatorMessage m;
    m.mutable_welcome()->set_worker_id("w1");
    v1::Task* t = m.add_tasks();
    t->set_task_id(1);
    v1::ShardTask* shard = t->mutable_shard();
    shard->set_job_id("job-1");
    shard->mutable_layout()->set_door_clearance_m(-1);
    shard->mutable_layout()->set_max_density_level(3);
    for (size_t i = 0; i < encoded.size(); ++i) {
      v1::ShardUnit* u = shard->add_units();
      u->set_unit(static_cast<int>(i));
      u->set_seed(11 + i);
      u->set_room(encoded[i].entry.room());
    }
    v1::Task* h = m.add_tasks();
    h->set_task_id(2);
    h->mutable_hyper()->mutable_key()->set_dominant("104");
    h->mutable_hyper()->mutable_key()->add_secondaries("9");
    h->mutable_hyper()->mutable_key()->add_secondaries("7");
    m.add_cancels()->set_task_id(5);
    Write("shard_task_fuzz", "shard_and_hyper.pb", m.SerializeAsString());
  }
  // A journal (see journal_fuzz.cc): a running job with its rooms, one result, attempts, a done
  // hyper key; and a finished job.
  {
    std::string journal;
    auto add = [&](const std::string& key, const std::string& value) {
      journal.push_back(static_cast<char>(key.size()));
      journal += key;
      journal.push_back(static_cast<char>(value.size() & 0xff));
      journal.push_back(static_cast<char>(value.size() >> 8));
      journal += value;
    };
    for (const std::string job : {"job-1", "job/2"}) {
      v1::JobRecord record;
      record.set_job_id(job);
      record.set_state(job == "job-1" ? v1::JOB_RUNNING : v1::JOB_DONE);
      record.mutable_options()->set_layouts_per_room(2);
      record.mutable_options()->set_shard_size(2);
      record.set_created_unix_ms(job == "job-1" ? 5 : 3);
      record.set_sealed(true);
      record.set_rooms(static_cast<int>(encoded.size()));
      add("j/" + job, record.SerializeAsString());
      for (size_t i = 0; i < encoded.size(); ++i) {
        v1::JournalRoom room = encoded[i].entry;
        room.clear_sk_json();
        add(absl::StrFormat("r/%s/%010d", job, i), room.SerializeAsString());
      }
      v1::JobEvent event;
      event.set_sequence(1);
      event.mutable_room()->set_room_id(encoded[0].id);
      event.mutable_room()->set_room_index(0);
      event.mutable_room()->set_layout_index(1);
      event.mutable_room()->mutable_layout()->set_room_id(encoded[0].id);
      add(absl::StrFormat("e/%s/%016d", job, 1), event.SerializeAsString());
      v1::JobEvent failed;
      failed.set_sequence(2);
      failed.mutable_room()->set_room_index(1);
      failed.mutable_room()->mutable_error()->set_code(3);
      failed.mutable_room()->mutable_error()->set_message("room 'x': shape: crosses itself");
      add(absl::StrFormat("e/%s/%016d", job, 2), failed.SerializeAsString());
      if (job != "job-1") {
        v1::JobEvent summary;
        summary.set_sequence(3);
        summary.mutable_summary()->set_state(v1::JOB_DONE);
        add(absl::StrFormat("e/%s/%016d", job, 3), summary.SerializeAsString());
      }
      add(absl::StrFormat("a/%s/%010d", job, 2), "1");
    }
    v1::HyperDoneRecord hyper;
    hyper.set_key("104|7,9");
    hyper.set_ok(true);
    add(absl::StrFormat("h/%020d/%s", 0, hyper.key()), hyper.SerializeAsString());
    hyper.set_key("104|");
    hyper.set_ok(false);
    hyper.set_error("no priors");
    add(absl::StrFormat("h/%020d/%s", 0, hyper.key()), hyper.SerializeAsString());
    Write("journal_fuzz", "two_jobs.bin", journal);

    // Indices and options no coordinator writes (found by review of Scheduler::Recover): a result
    // for room -1, one whose unit overflows int, attempts for unit -5, 2^31-1 layouts per room.
    journal.clear();
    v1::JobRecord record;
    record.set_job_id("j");
    record.set_state(v1::JOB_RUNNING);
    record.mutable_options()->set_layouts_per_room(2);
    add("j/j", record.SerializeAsString());
    add(absl::StrFormat("r/j/%010d", 0), encoded[0].entry.SerializeAsString());
    v1::JobEvent event;
    event.set_sequence(1);
    event.mutable_room()->set_room_index(-1);
    event.mutable_room()->set_layout_index(3);
    add(absl::StrFormat("e/j/%016d", 1), event.SerializeAsString());
    event.set_sequence(2);
    event.mutable_room()->set_room_index(2147483647);
    event.mutable_room()->set_layout_index(5);
    add(absl::StrFormat("e/j/%016d", 2), event.SerializeAsString());
    add("a/j/-0000000005", "2");
    Write("journal_fuzz", "bad_indices.bin", journal);
    journal.clear();
    record.mutable_options()->set_layouts_per_room(2147483647);
    add("j/j", record.SerializeAsString());
    add(absl::StrFormat("r/j/%010d", 0), encoded[0].entry.SerializeAsString());
    Write("journal_fuzz", "huge_layouts_per_room.bin", journal);
  }
  // Store records: the first byte picks the type (store_record_fuzz.cc).
  {
    auto record = [&](int kind, const std::string& name, const std::string& bytes) {
      Write("store_record_fuzz", name, std::string(1, static_cast<char>(kind)) + bytes);
    };
    record(0, "model.pb",
           store::ToRecord(*c.catalog.Find(c.rooms[0].objects[0].model_id)).SerializeAsString());
    priors::PairwisePriors p;
    p.dominant = "104";
    p.secondary = "7";
    p.poses = {{0.1, 0, 0.8, 3.1}, {-0.5, 0, 0.7, 3.0}, {1, 0, 0, 1.5}};
    p.samples_kept = 3;
    p.samples_removed = 1;
    record(1, "pairwise.pb", store::ToRecord(p).SerializeAsString());
    priors::PatternChains chains{"104", "7", {{0}, {1, 2}}, {}};
    record(2, "chains.pb", store::ToRecord(chains).SerializeAsString());
    priors::HyperRelation h;
    h.key = priors::HyperKey::Make("104", {"9", "7", "7"});
    h.prior_version = 2;
    h.priors = {{0, 1, 2}, {1, 0, 0}};
    record(3, "hyper.pb", store::ToRecord(h).SerializeAsString());
    priors::WallPriors wall{"104", {{0.05, 0}, {0.1, 0.2}}};
    record(4, "wall.pb", store::ToRecord(wall).SerializeAsString());
    store::StoreMeta meta{3, "dpc", "digest"};
    record(5, "meta.pb", store::ToRecord(meta).SerializeAsString());
    record(6, "hyper_key.pb", store::ToMessage(h.key).SerializeAsString());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 || std::strcmp(argv[1], "--write-seeds") != 0) {
    std::fprintf(stderr, "usage: %s --write-seeds DIR   (DIR: tests/fuzz/corpus)\n", argv[0]);
    return 2;
  }
  g_root = argv[2];
  corpus::CorpusOptions options;
  options.rooms = 6;
  options.seed = 1;
  const corpus::Corpus c = corpus::GenerateCorpus(options);
  if (c.rooms.size() < 6) {
    std::fprintf(stderr, "the corpus generator made %zu rooms\n", c.rooms.size());
    return 1;
  }
  JsonSeeds(c);
  ProtoSeeds(c);
  std::printf("wrote %d seeds under %s\n", g_written, g_root.c_str());
  return 0;
}
