// A prior store with a damaged table block: the rooms that need what it held fail with DATA_LOSS
// naming the room, the others are laid out, in one process (`layout`) and in a cluster (`submit`
// through a coordinator and a worker), and neither hangs nor retries forever.
#include <signal.h>

#include <fstream>
#include <memory>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rocksdb/db.h"
#include "rocksdb/options.h"
#include "tests/cluster/cluster_helpers.h"

namespace hl::cluster_test {
namespace {

// Room ids of errors.jsonl lines whose message says the store's data is damaged; fails the test
// for an error line that names no room.
std::set<std::string> DataLossRooms(const std::string& out_dir) {
  std::set<std::string> rooms;
  std::ifstream in(out_dir + "/errors.jsonl");
  std::string line;
  const std::regex room("\"room\":\"([^\"]+)\"");
  while (std::getline(in, line)) {
    std::smatch m;
    EXPECT_TRUE(std::regex_search(line, m, room)) << line;
    EXPECT_THAT(line, ::testing::HasSubstr("DATA_LOSS")) << line;
    if (m.size() > 1) rooms.insert(m[1].str());
  }
  return rooms;
}

TEST(StoreDamageTest, RoomsNeedingADamagedBlockFailWithDataLossAndTheRestAreLaidOut) {
  const std::string dir = TestDir("store_damage");
  const std::string store = dir + "/store";
  MakeCorpusAndStore(300, dir + "/corpus", store);
  CopyRooms(dir + "/corpus", 80, dir + "/in");

  // Every column family into tables, then a block of the largest table overwritten.
  {
    std::vector<std::string> names;
    ASSERT_TRUE(rocksdb::DB::ListColumnFamilies(rocksdb::DBOptions(), store, &names).ok());
    std::vector<rocksdb::ColumnFamilyDescriptor> families;
    for (const std::string& name : names)
      families.emplace_back(name, rocksdb::ColumnFamilyOptions());
    std::vector<rocksdb::ColumnFamilyHandle*> handles;
    rocksdb::DB* raw = nullptr;
    ASSERT_TRUE(rocksdb::DB::Open(rocksdb::DBOptions(), store, families, &handles, &raw).ok());
    std::unique_ptr<rocksdb::DB> db(raw);
    for (auto* handle : handles) ASSERT_TRUE(db->Flush(rocksdb::FlushOptions(), handle).ok());
    for (auto* handle : handles) ASSERT_TRUE(db->DestroyColumnFamilyHandle(handle).ok());
  }
  ASSERT_NE(DamageLargestFile(store, ".sst", 0.4, 512), "");

  // One process: exit 2 (some rooms failed), each failure DATA_LOSS naming its room.
  Child layout({"layout", "--store", store, "--in", dir + "/in", "--out", dir + "/single", "--seed",
                "7", "--no-previews"},
               dir + "/layout");
  ASSERT_EQ(layout.Wait(absl::Seconds(120)), 2) << layout.Stderr();
  const std::set<std::string> single = DataLossRooms(dir + "/single");
  EXPECT_FALSE(single.empty());
  EXPECT_LT(single.size(), 80u);
  const auto single_layouts = LayoutsWithoutTiming(dir + "/single");
  EXPECT_EQ(single_layouts.size() + single.size(), 80u);

  // A cluster on the same store: the job ends (no reconnect loop), the same way.
  const std::string port_file = dir + "/coordinator.port";
  Child coordinator(
      {"coordinator", "--listen", "127.0.0.1:0", "--port-file", port_file, "--store", store},
      dir + "/coordinator");
  const int port = ReadPortFile(port_file);
  ASSERT_GT(port, 0) << coordinator.Stderr();
  Child worker({"worker", "--coordinator", absl::StrCat("127.0.0.1:", port)}, dir + "/worker");
  Child submit({"submit", "--coordinator", absl::StrCat("127.0.0.1:", port), "--in", dir + "/in",
                "--out", dir + "/cluster", "--seed", "7", "--no-previews"},
               dir + "/submit");
  ASSERT_EQ(submit.Wait(absl::Seconds(120)), 2) << submit.Stderr();
  const std::set<std::string> cluster = DataLossRooms(dir + "/cluster");
  EXPECT_EQ(cluster, single);
  EXPECT_EQ(LayoutsWithoutTiming(dir + "/cluster"), single_layouts);
  EXPECT_TRUE(worker.running()) << worker.Stderr();
  EXPECT_TRUE(coordinator.running()) << coordinator.Stderr();
}

}  // namespace
}  // namespace hl::cluster_test
