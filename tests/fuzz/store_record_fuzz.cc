// Prior store records as the RocksDB store and the store service's clients decode them
// (store::FromRecord, store::FromMessage). The first byte picks the record type, the rest is the
// serialized record. An accepted record re-encodes to one that decodes to the same encoding.
#include <string>

#include "store/record_convert.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

template <typename Record>
void RoundTrip(const uint8_t* data, size_t size) {
  Record record;
  if (!record.ParseFromArray(data, static_cast<int>(size))) return;
  auto value = hl::store::FromRecord(record);
  if (!value.ok()) return;
  const std::string encoded = hl::store::ToRecord(*value).SerializeAsString();
  Record again;
  hl::fuzz::Check(again.ParseFromString(encoded), "a written record parses");
  auto value2 = hl::store::FromRecord(again);
  hl::fuzz::Check(value2.ok(), "a written record is valid");
  hl::fuzz::Check(hl::store::ToRecord(*value2).SerializeAsString() == encoded,
                  "records round-trip");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace pb = hyperlayout::v1;
  if (size == 0) return 0;
  const uint8_t kind = data[0] % 7;
  ++data;
  --size;
  switch (kind) {
    case 0:
      RoundTrip<pb::ModelRecord>(data, size);
      break;
    case 1:
      RoundTrip<pb::PairwiseRecord>(data, size);
      break;
    case 2:
      RoundTrip<pb::ChainsRecord>(data, size);
      break;
    case 3:
      RoundTrip<pb::HyperRecord>(data, size);
      break;
    case 4:
      RoundTrip<pb::WallRecord>(data, size);
      break;
    case 5:
      RoundTrip<pb::MetaRecord>(data, size);
      break;
    case 6: {
      pb::HyperKeyMessage message;
      if (!message.ParseFromArray(data, static_cast<int>(size))) break;
      const hl::priors::HyperKey key = hl::store::FromMessage(message);
      hl::fuzz::Check(hl::store::FromMessage(hl::store::ToMessage(key)) == key,
                      "hyper keys round-trip");
      break;
    }
  }
  return 0;
}
