#include "core/formats/dataset_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "coordinator/job_input.h"
#include "core/formats/sk_format.h"
#include "core/scene/scene.h"
#include "tests/testing/scene_builders.h"
#include "tests/testing/test_data.h"

namespace hl::coordinator {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

fs::path TempDir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() /
                 ("hl_dataset_reader_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// One SK document (a line of its own, newline included) holding the rooms `ids`.
std::string Document(const std::vector<std::string>& ids) {
  std::vector<scene::Room> rooms;
  rooms.reserve(ids.size());
  for (const std::string& id : ids) rooms.push_back(::hl::testing::RectRoom(id, 3, 4));
  return formats::WriteSkDocument(rooms, scene::ModelCatalog(), "test");
}

struct Read {
  std::string file;
  std::vector<std::string> room_ids;  // empty when the document failed
  std::string error;                  // the document's error, if any
};

Read ReadOne(const formats::DatasetItem& item) {
  Read out{item.file, {}, ""};
  if (!item.scene.ok()) {
    out.error = std::string(item.scene.status().message());
    return out;
  }
  for (const auto& room : item.scene->rooms) {
    if (room.ok()) out.room_ids.push_back(room->room.id);
  }
  return out;
}

TEST(DatasetReaderTest, FolderYieldsFilesByNameAndParsesEachOnlyWhenAsked) {
  const fs::path dir = TempDir("folder");
  ::hl::testing::WriteFile(dir / "b.json", "{\"rooms\": [");
  ::hl::testing::WriteFile(dir / "a.json", Document({"ra"}));
  ::hl::testing::WriteFile(dir / "c.json", Document({"rc1", "rc2"}));
  ::hl::testing::WriteFile(dir / "notes.txt", "not a room");
  absl::StatusOr<std::unique_ptr<formats::DatasetReader>> reader =
      formats::DatasetReader::Open(dir.string());
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->parsed(), 0);
  std::optional<formats::DatasetItem> item = (*reader)->Next();
  ASSERT_TRUE(item.has_value());
  EXPECT_EQ((*reader)->parsed(), 1);
  EXPECT_EQ(item->file, "a.json");
  EXPECT_EQ(ReadOne(*item).room_ids, std::vector<std::string>{"ra"});
  item = (*reader)->Next();
  ASSERT_TRUE(item.has_value());
  EXPECT_EQ(item->file, "b.json");
  EXPECT_THAT(ReadOne(*item).error, HasSubstr("b.json"));
  item = (*reader)->Next();
  ASSERT_TRUE(item.has_value());
  EXPECT_EQ(ReadOne(*item).room_ids, (std::vector<std::string>{"rc1", "rc2"}));
  EXPECT_FALSE((*reader)->Next().has_value());
  EXPECT_EQ((*reader)->parsed(), 3);
  fs::remove_all(dir);
}

TEST(DatasetReaderTest, JsonLinesSkipEmptyLinesAndReportABadLineByNumberWhileTheRestGoesOn) {
  const fs::path dir = TempDir("jsonl");
  const fs::path file = dir / "rooms.jsonl";
  ::hl::testing::WriteFile(
      file, Document({"r1"}) + "\n  \n" + "{\"rooms\": [\n" + Document({"r4a", "r4b"}));
  absl::StatusOr<std::unique_ptr<formats::DatasetReader>> reader =
      formats::DatasetReader::Open(file.string());
  ASSERT_TRUE(reader.ok()) << reader.status();
  std::vector<Read> got;
  while (std::optional<formats::DatasetItem> item = (*reader)->Next())
    got.push_back(ReadOne(*item));
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].file, "rooms.jsonl.line1.json");
  EXPECT_EQ(got[0].room_ids, std::vector<std::string>{"r1"});
  EXPECT_EQ(got[1].file, "rooms.jsonl.line4.json");
  EXPECT_THAT(got[1].error, HasSubstr("rooms.jsonl.line4.json"));
  EXPECT_EQ(got[2].file, "rooms.jsonl.line5.json");
  EXPECT_EQ(got[2].room_ids, (std::vector<std::string>{"r4a", "r4b"}));
  fs::remove_all(dir);
}

// The reader takes nothing past the line it returns: lines appended after the first was read are
// read too, so the file is never read ahead (let alone whole).
TEST(DatasetReaderTest, JsonLinesAreReadOneLineAtATime) {
  const fs::path dir = TempDir("lazy");
  const fs::path file = dir / "rooms.jsonl";
  ::hl::testing::WriteFile(file, Document({"first"}));
  absl::StatusOr<std::unique_ptr<formats::DatasetReader>> reader =
      formats::DatasetReader::Open(file.string());
  ASSERT_TRUE(reader.ok()) << reader.status();
  std::optional<formats::DatasetItem> item = (*reader)->Next();
  ASSERT_TRUE(item.has_value());
  EXPECT_EQ(ReadOne(*item).room_ids, std::vector<std::string>{"first"});
  EXPECT_EQ((*reader)->parsed(), 1);
  std::ofstream(file, std::ios::app) << Document({"second"}) << Document({"third"});
  std::vector<std::string> later;
  while ((item = (*reader)->Next())) {
    for (const std::string& id : ReadOne(*item).room_ids) later.push_back(id);
  }
  EXPECT_EQ(later, (std::vector<std::string>{"second", "third"}));
  EXPECT_EQ((*reader)->parsed(), 3);
  fs::remove_all(dir);
}

TEST(DatasetReaderTest, SingleFileIsOneDocument) {
  const fs::path dir = TempDir("single");
  ::hl::testing::WriteFile(dir / "one.json", Document({"x", "y"}));
  absl::StatusOr<std::unique_ptr<formats::DatasetReader>> reader =
      formats::DatasetReader::Open((dir / "one.json").string());
  ASSERT_TRUE(reader.ok()) << reader.status();
  std::optional<formats::DatasetItem> item = (*reader)->Next();
  ASSERT_TRUE(item.has_value());
  EXPECT_EQ(item->file, "one.json");
  EXPECT_EQ(ReadOne(*item).room_ids, (std::vector<std::string>{"x", "y"}));
  EXPECT_FALSE((*reader)->Next().has_value());
  EXPECT_EQ(formats::DatasetReader::Open((dir / "missing.json").string()).status().code(),
            absl::StatusCode::kNotFound);
  fs::remove_all(dir);
}

// Under confinement a .jsonl file must be a regular file under the root (a link out of it is
// refused like a missing file), and max_file_bytes caps each line, not the file.
TEST(DatasetReaderTest, ConfinedJsonLinesCapEachLineAndStayUnderTheRoot) {
  const fs::path dir = TempDir("confined");
  const fs::path root = dir / "root";
  fs::create_directories(root);
  const std::string small = Document({"small"});
  const std::string big = Document({"big_room_with_a_long_id_" + std::string(200, 'b')});
  ::hl::testing::WriteFile(root / "rooms.jsonl", small + big + small);
  ::hl::testing::WriteFile(dir / "outside.jsonl", small);
  fs::create_symlink(dir / "outside.jsonl", root / "link.jsonl");
  formats::DatasetConfinement confinement;
  confinement.root = root.string();
  confinement.max_file_bytes = big.size() - 10;
  ASSERT_LT(small.size(), confinement.max_file_bytes);
  absl::StatusOr<std::unique_ptr<formats::DatasetReader>> reader =
      formats::DatasetReader::OpenConfined("rooms.jsonl", confinement);
  ASSERT_TRUE(reader.ok()) << reader.status();
  std::vector<formats::DatasetItem> items;
  while (std::optional<formats::DatasetItem> item = (*reader)->Next())
    items.push_back(*std::move(item));
  ASSERT_EQ(items.size(), 3u);
  EXPECT_TRUE(items[0].scene.ok());
  EXPECT_EQ(items[1].scene.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(items[1].scene.status().message(), HasSubstr("rooms.jsonl.line2.json"));
  EXPECT_EQ(ReadOne(items[2]).room_ids, std::vector<std::string>{"small"});
  absl::StatusOr<std::unique_ptr<formats::DatasetReader>> link =
      formats::DatasetReader::OpenConfined("link.jsonl", confinement);
  absl::StatusOr<std::unique_ptr<formats::DatasetReader>> missing =
      formats::DatasetReader::OpenConfined("missing.jsonl", confinement);
  EXPECT_EQ(link.status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(link.status().message().substr(link.status().message().find(':')),
            missing.status().message().substr(missing.status().message().find(':')));
  fs::remove_all(dir);
}

// RoomWindow and JobInput (coordinator/job_input.h): how a job client reads a dataset.

// One pass of `input`: per document, its name and its room ids, or "error: <message>".
std::vector<std::string> Pass(JobInput& input) {
  std::vector<std::string> out;
  EXPECT_TRUE(input.Rewind().ok());
  while (std::optional<formats::DatasetItem> item = input.Next()) {
    std::string line = item->file + ":";
    if (!item->scene.ok()) {
      line += " error: " + std::string(item->scene.status().message());
    } else {
      for (const auto& room : item->scene->rooms) line += " " + (room.ok() ? room->room.id : "?");
    }
    out.push_back(line);
  }
  return out;
}

TEST(RoomWindowTest, AdmitsWhatFitsBesideTheRoomsHeldAndALargerDocumentOnlyAlone) {
  RoomWindow window(10);
  EXPECT_TRUE(window.TryAdmit(6));
  EXPECT_TRUE(window.TryAdmit(4));
  EXPECT_FALSE(window.TryAdmit(1));
  EXPECT_EQ(window.held(), 10);
  window.Release(4);
  EXPECT_FALSE(window.TryAdmit(5));  // 6 + 5 > 10
  EXPECT_TRUE(window.TryAdmit(3));
  window.Release(9);
  EXPECT_EQ(window.held(), 0);
  EXPECT_TRUE(window.TryAdmit(25));  // larger than the window, and nothing else held
  EXPECT_FALSE(window.TryAdmit(1));
  EXPECT_EQ(window.max_held(), 25);
}

TEST(RoomWindowTest, AdmitTimesOutWhileFullAndWaitsForARelease) {
  RoomWindow window(4);
  ASSERT_TRUE(window.TryAdmit(4));
  EXPECT_EQ(window.Admit(1, absl::Milliseconds(1)), RoomWindow::Admitted::kTimedOut);
  EXPECT_EQ(window.held(), 4);
  // Another thread releases: the waiting Admit is admitted, and never beside all four rooms.
  std::thread releaser([&window] { window.Release(2); });
  EXPECT_EQ(window.Admit(2), RoomWindow::Admitted::kYes);
  releaser.join();
  EXPECT_EQ(window.held(), 4);
  EXPECT_EQ(window.max_held(), 4);
}

// An Admit that asks for more free room than it takes waits until that much is free: one room
// released of a full window is not enough.
TEST(RoomWindowTest, AdmitWithFreeAtLeastWaitsForThatMuchRoom) {
  RoomWindow window(8);
  ASSERT_TRUE(window.TryAdmit(8));
  window.Release(1);
  EXPECT_EQ(window.Admit(1, absl::Milliseconds(1), 4), RoomWindow::Admitted::kTimedOut);
  EXPECT_EQ(window.held(), 7);
  window.Release(3);
  EXPECT_EQ(window.Admit(1, absl::Milliseconds(1), 4), RoomWindow::Admitted::kYes);
  EXPECT_EQ(window.held(), 5);
  // More than the window can ever free: admitted once nothing is held, as a large document is.
  window.Release(5);
  EXPECT_EQ(window.Admit(1, absl::Milliseconds(1), 100), RoomWindow::Admitted::kYes);
  EXPECT_EQ(window.held(), 1);
}

TEST(RoomWindowTest, StopEndsAWaitingAdmitWithNothingAdmitted) {
  RoomWindow window(2);
  ASSERT_TRUE(window.TryAdmit(2));
  std::thread stopper([&window] { window.Stop(); });
  EXPECT_EQ(window.Admit(1), RoomWindow::Admitted::kStopped);
  stopper.join();
  EXPECT_EQ(window.held(), 2);
  EXPECT_FALSE(window.TryAdmit(0));
}

// Each pass of a .jsonl input reads the same documents from the first line again, the broken
// line as its own error naming the line.
TEST(JobInputTest, JsonLinesPassesYieldTheSameDocumentsWithABadLineAsItsError) {
  const fs::path dir = TempDir("input_jsonl");
  const fs::path file = dir / "rooms.jsonl";
  ::hl::testing::WriteFile(file, Document({"a"}) + "{\"rooms\": [\n" + Document({"c1", "c2"}));
  absl::StatusOr<std::unique_ptr<JobInput>> input = OpenPathInput(file.string());
  ASSERT_TRUE(input.ok()) << input.status();
  const std::vector<std::string> first = Pass(**input);
  ASSERT_EQ(first.size(), 3u);
  EXPECT_EQ(first[0], "rooms.jsonl.line1.json: a");
  EXPECT_THAT(first[1], HasSubstr("rooms.jsonl.line2.json: error: "));
  EXPECT_THAT(first[1], HasSubstr("file 'rooms.jsonl.line2.json'"));
  EXPECT_EQ(first[2], "rooms.jsonl.line3.json: c1 c2");
  EXPECT_EQ(Pass(**input), first);
  fs::remove_all(dir);
}

TEST(JobInputTest, FolderPassesYieldFilesByNameAndMissingPathIsNotFound) {
  const fs::path dir = TempDir("input_folder");
  ::hl::testing::WriteFile(dir / "b.json", Document({"rb"}));
  ::hl::testing::WriteFile(dir / "a.json", Document({"ra"}));
  absl::StatusOr<std::unique_ptr<JobInput>> input = OpenPathInput(dir.string());
  ASSERT_TRUE(input.ok()) << input.status();
  EXPECT_THAT(Pass(**input), ElementsAre("a.json: ra", "b.json: rb"));
  EXPECT_THAT(Pass(**input), ElementsAre("a.json: ra", "b.json: rb"));
  EXPECT_EQ(OpenPathInput((dir / "missing").string()).status().code(), absl::StatusCode::kNotFound);
  fs::remove_all(dir);
}

TEST(JobInputTest, MemoryInputPassesCopyTheDatasetFromTheStart) {
  Dataset dataset;
  dataset.files = {"x.json", "y.json"};
  dataset.scenes.push_back(formats::ParseSkScene(Document({"rx"}), "x.json"));
  dataset.scenes.push_back(absl::NotFoundError("file 'y.json': gone"));
  std::unique_ptr<JobInput> input = MemoryInput(dataset);
  EXPECT_THAT(Pass(*input), ElementsAre("x.json: rx", "y.json: error: file 'y.json': gone"));
  EXPECT_THAT(Pass(*input), ElementsAre("x.json: rx", "y.json: error: file 'y.json': gone"));
}

}  // namespace
}  // namespace hl::coordinator
