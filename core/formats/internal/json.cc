#include "core/formats/internal/json.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "rapidjson/error/en.h"

namespace hl::formats::internal {

std::string Basename(absl::string_view path) {
  const size_t slash = path.find_last_of('/');
  return std::string(slash == absl::string_view::npos ? path : path.substr(slash + 1));
}

namespace {

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

struct Prescan {
  // Offset of the bracket that opens level kMaxJsonDepth + 1, or npos.
  size_t too_deep_at = absl::string_view::npos;
  // [begin, end) of the numbers other than "0" and "-0" whose digits are all zero ("0e400",
  // "-0.000E+30", "0.0000000000000000000000000").
  std::vector<std::pair<size_t, size_t>> zero_numbers;
  // Offset of the first number of 10^309 or more, or npos.
  size_t too_big_at = absl::string_view::npos;
};

// One pass over the text outside strings. Text that is not JSON is left for the parser to report.
Prescan ScanJson(absl::string_view text) {
  Prescan out;
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) {
        out.too_deep_at = i;
        return out;
      }
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == '-' || IsDigit(c)) {
      // A number: -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?, its digits all zero or not,
      // and its decimal magnitude: the value is below 10^(magnitude + 1).
      const size_t begin = i;
      size_t j = c == '-' ? i + 1 : i;
      bool all_zero = true, well_formed = false, fraction_or_exponent = false;
      int64_t magnitude = -1;  // from the digits: int digits - 1, or -(zeros after the point + 1)
      const size_t int_begin = j;
      for (; j < text.size() && IsDigit(text[j]); ++j) {
        all_zero = all_zero && text[j] == '0';
        if (!all_zero) ++magnitude;
      }
      well_formed = j == int_begin + 1 || (j > int_begin && text[int_begin] != '0');
      if (well_formed && j < text.size() && text[j] == '.') {
        const size_t frac_begin = ++j;
        for (; j < text.size() && IsDigit(text[j]); ++j) {
          if (all_zero && text[j] == '0') --magnitude;
          all_zero = all_zero && text[j] == '0';
        }
        well_formed = j > frac_begin;
        fraction_or_exponent = true;
      }
      if (well_formed && j < text.size() && (text[j] == 'e' || text[j] == 'E')) {
        ++j;
        const bool negative = j < text.size() && text[j] == '-';
        if (j < text.size() && (text[j] == '+' || text[j] == '-')) ++j;
        const size_t exp_begin = j;
        int64_t exponent = 0;
        for (; j < text.size() && IsDigit(text[j]); ++j) {
          exponent = std::min<int64_t>(exponent * 10 + (text[j] - '0'), 1'000'000);
        }
        magnitude += negative ? -exponent : exponent;
        well_formed = j > exp_begin;
        fraction_or_exponent = true;
      }
      if (well_formed && all_zero && fraction_or_exponent) {
        out.zero_numbers.emplace_back(begin, j);
      } else if (well_formed && !all_zero && magnitude > 308 &&
                 out.too_big_at == absl::string_view::npos) {
        out.too_big_at = begin;
      }
      i = std::max(j, begin + 1) - 1;
    }
  }
  return out;
}

}  // namespace

absl::Status ParseJson(absl::string_view text, absl::string_view context,
                       rapidjson::Document& doc) {
  const Prescan scan = ScanJson(text);
  if (scan.too_deep_at != absl::string_view::npos) {
    doc.SetNull();
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: invalid JSON at offset %d: arrays and objects nested deeper than %d "
                        "levels",
                        context, scan.too_deep_at, kMaxJsonDepth));
  }
  if (scan.too_big_at != absl::string_view::npos) {
    // RapidJSON 1.1.0's full-precision strtod reads past its table of powers of ten for such
    // numbers with many digits (it reports the short ones as too big itself).
    doc.SetNull();
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: invalid JSON at offset %d: Number too big to be stored in double.",
                        context, scan.too_big_at));
  }
  if (!scan.zero_numbers.empty()) {
    // RapidJSON 1.1.0's full-precision strtod takes all-zero digits with a decimal exponent beyond
    // +-22 (written, or from the digits after the point) to its DiyFp path, which calls clz(0)
    // (undefined). Such a number is zero: it is written "0.0" or "-0.0" followed by spaces (the
    // same value and sign, the same offsets for error messages).
    std::string copy(text);
    for (const auto& [begin, end] : scan.zero_numbers) {
      // "0.0" or "-0.0" (a double zero, keeping the sign) fits: the shortest such number is 3
      // characters, 4 with its minus.
      const size_t zero = copy[begin] == '-' ? begin + 1 : begin;
      copy.replace(zero, 3, "0.0");
      std::fill(copy.begin() + zero + 3, copy.begin() + end, ' ');
    }
    doc.Parse<kParseFlags>(copy.data(), copy.size());
  } else {
    doc.Parse<kParseFlags>(text.data(), text.size());
  }
  if (doc.HasParseError()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: invalid JSON at offset %d: %s", context, doc.GetErrorOffset(),
                        rapidjson::GetParseError_En(doc.GetParseError())));
  }
  return absl::OkStatus();
}

std::string ToJson(const JsonValue& value) {
  rapidjson::StringBuffer buffer;
  JsonWriter writer(buffer);
  value.Accept(writer);
  return std::string(buffer.GetString(), buffer.GetSize());
}

absl::Status FieldError(absl::string_view prefix, absl::string_view field, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(prefix, ": ", field, ": ", what));
}

const JsonValue* FindMember(const JsonValue& obj, const char* name) {
  if (!obj.IsObject()) return nullptr;
  auto it = obj.FindMember(name);
  if (it == obj.MemberEnd() || it->value.IsNull()) return nullptr;
  return &it->value;
}

absl::StatusOr<double> ReadFinite(const JsonValue* v, absl::string_view prefix,
                                  absl::string_view field) {
  if (v == nullptr) return FieldError(prefix, field, "missing");
  if (!v->IsNumber()) return FieldError(prefix, field, "not a number");
  const double d = v->GetDouble();
  if (!std::isfinite(d)) return FieldError(prefix, field, "not finite");
  return d;
}

absl::StatusOr<scene::Vec3> ReadVec3(const JsonValue* v, absl::string_view prefix,
                                     absl::string_view field) {
  if (v == nullptr) return FieldError(prefix, field, "missing");
  if (!v->IsArray() || v->Size() != 3) {
    return FieldError(prefix, field, "expected an array of 3 numbers");
  }
  double out[3];
  for (rapidjson::SizeType i = 0; i < 3; ++i) {
    const JsonValue& e = (*v)[i];
    if (!e.IsNumber()) return FieldError(prefix, field, absl::StrFormat("[%d] is not a number", i));
    out[i] = e.GetDouble();
    if (!std::isfinite(out[i]))
      return FieldError(prefix, field, absl::StrFormat("[%d] is not finite", i));
  }
  return scene::Vec3{out[0], out[1], out[2]};
}

absl::StatusOr<scene::Aabb3> ReadAabb3(const JsonValue* v, absl::string_view prefix,
                                       absl::string_view field) {
  if (v == nullptr) return FieldError(prefix, field, "missing");
  if (!v->IsObject()) return FieldError(prefix, field, "expected {\"min\": [..], \"max\": [..]}");
  scene::Aabb3 box;
  const std::string min_field = absl::StrCat(field, ".min");
  const std::string max_field = absl::StrCat(field, ".max");
  auto min = ReadVec3(FindMember(*v, "min"), prefix, min_field);
  if (!min.ok()) return min.status();
  auto max = ReadVec3(FindMember(*v, "max"), prefix, max_field);
  if (!max.ok()) return max.status();
  box.min = *min;
  box.max = *max;
  if (box.min.x > box.max.x || box.min.y > box.max.y || box.min.z > box.max.z) {
    return FieldError(prefix, field, "min exceeds max (negative size)");
  }
  return box;
}

absl::StatusOr<std::string> ReadString(const JsonValue* v, absl::string_view prefix,
                                       absl::string_view field) {
  if (v == nullptr) return FieldError(prefix, field, "missing");
  if (!v->IsString()) return FieldError(prefix, field, "not a string");
  return std::string(v->GetString(), v->GetStringLength());
}

JsonValue MakeString(absl::string_view s, JsonAllocator& alloc) {
  return JsonValue(s.data(), static_cast<rapidjson::SizeType>(s.size()), alloc);
}

JsonValue MakeVec3(const scene::Vec3& v, JsonAllocator& alloc) {
  JsonValue a(rapidjson::kArrayType);
  a.Reserve(3, alloc);
  a.PushBack(v.x, alloc).PushBack(v.y, alloc).PushBack(v.z, alloc);
  return a;
}

JsonValue MakeAabb3(const scene::Aabb3& box, JsonAllocator& alloc) {
  JsonValue o(rapidjson::kObjectType);
  o.AddMember("min", MakeVec3(box.min, alloc), alloc);
  o.AddMember("max", MakeVec3(box.max, alloc), alloc);
  return o;
}

void SetMember(JsonValue& obj, const char* name, JsonValue value, JsonAllocator& alloc) {
  auto it = obj.FindMember(name);
  if (it != obj.MemberEnd()) {
    it->value = std::move(value);
  } else {
    obj.AddMember(JsonValue(name, alloc), std::move(value), alloc);
  }
}

}  // namespace hl::formats::internal
