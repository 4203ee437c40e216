// The coordinator's recovery from its journal (coordinator::DecodeJournalEntry, as the
// journal's reads call it, and Scheduler::Recover on what it decodes): a journal whose entries
// come from the input, read in key order as RocksDB iterates them.
// Input: entries [key length: 1 byte][key][value length: 2 bytes, little endian][value]; a cut
// entry at the end is dropped.
#include <map>
#include <string>

#include "coordinator/clock.h"
#include "coordinator/journal.h"
#include "coordinator/scheduler.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

using namespace hl::coordinator;

class InputJournal final : public Journal {
 public:
  explicit InputJournal(std::map<std::string, std::string> entries)
      : entries_(std::move(entries)) {}
  absl::Status PutJob(const v1::JobRecord&) override { return absl::OkStatus(); }
  absl::Status PutRoom(absl::string_view, int, const v1::JournalRoom&) override {
    return absl::OkStatus();
  }
  absl::Status PutEvent(absl::string_view, const v1::JobEvent&) override {
    return absl::OkStatus();
  }
  absl::Status PutAttempts(absl::string_view, int, int) override { return absl::OkStatus(); }
  absl::Status PutHyperDone(const v1::HyperDoneRecord&) override { return absl::OkStatus(); }
  absl::Status DeleteHyperDone(const std::vector<HyperRecordKey>&) override {
    return absl::OkStatus();
  }
  absl::Status DeleteJob(absl::string_view) override { return absl::OkStatus(); }
  absl::Status Scan(absl::string_view begin, absl::string_view end,
                    const EntryFn& entry) const override {
    for (auto it = entries_.lower_bound(std::string(begin));
         it != entries_.end() && (end.empty() || it->first < end); ++it) {
      if (!entry(it->first, it->second)) break;
    }
    return absl::OkStatus();
  }

 private:
  std::map<std::string, std::string> entries_;  // bytewise key order, as RocksDB iterates
};

class FixedClock final : public Clock {
 public:
  absl::Time Now() const override { return absl::FromUnixSeconds(1'000'000); }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::map<std::string, std::string> entries;
  size_t at = 0;
  while (at < size) {
    const size_t key_size = data[at++];
    if (size - at < key_size + 2) break;
    std::string key(reinterpret_cast<const char*>(data + at), key_size);
    at += key_size;
    const size_t value_size = data[at] | (size_t{data[at + 1]} << 8);
    at += 2;
    if (size - at < value_size) break;
    entries[std::move(key)] = std::string(reinterpret_cast<const char*>(data + at), value_size);
    at += value_size;
  }
  InputJournal journal(std::move(entries));
  FixedClock clock;
  Scheduler scheduler(SchedulerOptions{}, &clock, &journal, nullptr);
  (void)scheduler.Recover();
  return 0;
}
