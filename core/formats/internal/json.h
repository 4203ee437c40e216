// Private helpers of hl::formats: RapidJSON parsing with field-naming errors, file IO and
// deterministic serialisation. Nothing outside core/formats includes this header.
#pragma once

#ifndef RAPIDJSON_HAS_STDSTRING
#define RAPIDJSON_HAS_STDSTRING 1
#endif

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/scene/scene.h"
#include "rapidjson/document.h"
#include "rapidjson/stringbuffer.h"
#include "rapidjson/writer.h"

namespace hl::formats::internal {

using JsonValue = rapidjson::Value;
using JsonAllocator = rapidjson::Document::AllocatorType;

// Full-precision numbers (doubles read back bit for bit what Writer wrote) and NaN/Infinity
// literals, so that a NaN is reported with its field instead of as a syntax error; strings must be
// valid UTF-8; the parser keeps its own stack (no recursion, whatever the input's nesting).
inline constexpr unsigned kParseFlags =
    rapidjson::kParseFullPrecisionFlag | rapidjson::kParseNanAndInfFlag |
    rapidjson::kParseValidateEncodingFlag | rapidjson::kParseIterativeFlag;

// Arrays and objects nested deeper than this are rejected by ParseJson (the DOM walks that write
// documents back, copy and compare values recurse). The formats nest 5 levels at most.
inline constexpr int kMaxJsonDepth = 64;

// "dir/x.json" -> "x.json".
std::string Basename(absl::string_view path);

// Parses `text` into `doc`. InvalidArgument "<context>: invalid JSON at offset N: <reason>", also
// for arrays and objects nested deeper than kMaxJsonDepth and strings that are not UTF-8.
absl::Status ParseJson(absl::string_view text, absl::string_view context, rapidjson::Document& doc);

// Compact, deterministic serialisation (member order as stored, shortest round-trip doubles).
// Non-finite numbers become NaN / Infinity / -Infinity, which ParseJson reads back.
std::string ToJson(const JsonValue& value);
// The writer ToJson uses, for documents written piece by piece: NaN/Infinity are written as the
// literals kParseFlags reads (a rejected room keeps its bad number and the rest of the document
// is still written; the default writer stops at it).
using JsonWriter = rapidjson::Writer<rapidjson::StringBuffer, rapidjson::UTF8<>, rapidjson::UTF8<>,
                                     rapidjson::CrtAllocator, rapidjson::kWriteNanAndInfFlag>;

// Field errors. `prefix` names the file/room ("file 'x.json': room 'r'"), `field` the JSON path
// ("objList[3].translate"). The result is InvalidArgument "<prefix>: <field>: <what>".
absl::Status FieldError(absl::string_view prefix, absl::string_view field, absl::string_view what);

// Member `name` of object `obj`, or nullptr when `obj` is not an object, the member is absent
// or null.
const JsonValue* FindMember(const JsonValue& obj, const char* name);

// Readers of typed fields. Each returns InvalidArgument naming prefix and field on a wrong type,
// a non-finite number or (for the Require* forms) a missing value.
absl::StatusOr<double> ReadFinite(const JsonValue* v, absl::string_view prefix,
                                  absl::string_view field);
absl::StatusOr<scene::Vec3> ReadVec3(const JsonValue* v, absl::string_view prefix,
                                     absl::string_view field);
// {"min": [x, y, z], "max": [x, y, z]} with min <= max.
absl::StatusOr<scene::Aabb3> ReadAabb3(const JsonValue* v, absl::string_view prefix,
                                       absl::string_view field);
absl::StatusOr<std::string> ReadString(const JsonValue* v, absl::string_view prefix,
                                       absl::string_view field);

// Builders (values allocated with `alloc`).
JsonValue MakeString(absl::string_view s, JsonAllocator& alloc);
JsonValue MakeVec3(const scene::Vec3& v, JsonAllocator& alloc);
JsonValue MakeAabb3(const scene::Aabb3& box, JsonAllocator& alloc);
// Sets member `name` of `obj` to `value`, replacing it in place when present (keeps member
// order) and appending it otherwise.
void SetMember(JsonValue& obj, const char* name, JsonValue value, JsonAllocator& alloc);

}  // namespace hl::formats::internal
