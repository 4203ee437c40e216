#include "core/formats/catalog_json.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/base/status_macros.h"
#include "core/formats/internal/json.h"

namespace hl::formats {
namespace {

using internal::FieldError;
using internal::FindMember;
using internal::JsonValue;

absl::StatusOr<scene::Model> ParseEntry(const std::string& id, const JsonValue& v,
                                        absl::string_view prefix) {
  if (!v.IsObject()) return absl::InvalidArgumentError(absl::StrCat(prefix, ": not an object"));
  scene::Model model;
  model.id = id;
  HL_ASSIGN_OR_RETURN(model.category,
                      internal::ReadString(FindMember(v, "category"), prefix, "category"));
  HL_ASSIGN_OR_RETURN(model.bbox, internal::ReadAabb3(FindMember(v, "bbox"), prefix, "bbox"));
  model.tier = scene::DefaultTierForCategory(model.category);
  model.dominant = scene::DefaultDominantForCategory(model.category);
  if (const JsonValue* tier = FindMember(v, "tier")) {
    HL_ASSIGN_OR_RETURN(const std::string name, internal::ReadString(tier, prefix, "tier"));
    const std::optional<scene::Tier> parsed = scene::ParseTier(name);
    if (!parsed) {
      return FieldError(
          prefix, "tier",
          absl::StrFormat("unknown tier '%s' (rug|floor|surface|wall|ceiling)", name));
    }
    model.tier = *parsed;
  }
  if (const JsonValue* dominant = FindMember(v, "dominant")) {
    if (!dominant->IsBool()) return FieldError(prefix, "dominant", "not a boolean");
    model.dominant = dominant->GetBool();
  }
  return model;
}

}  // namespace

absl::StatusOr<CatalogReadResult> ParseModelCatalog(absl::string_view json_text,
                                                    absl::string_view name) {
  const std::string context = absl::StrFormat("file '%s'", name);
  rapidjson::Document doc;
  HL_RETURN_IF_ERROR(internal::ParseJson(json_text, context, doc));
  if (!doc.IsObject())
    return absl::InvalidArgumentError(absl::StrCat(context, ": not a JSON object"));
  CatalogReadResult result;
  for (auto it = doc.MemberBegin(); it != doc.MemberEnd(); ++it) {
    const std::string id(it->name.GetString(), it->name.GetStringLength());
    const std::string prefix = absl::StrFormat("%s: model '%s'", context, id);
    if (id.empty()) {
      result.errors.push_back(absl::InvalidArgumentError(absl::StrCat(prefix, ": empty id")));
      continue;
    }
    absl::StatusOr<scene::Model> model = ParseEntry(id, it->value, prefix);
    if (!model.ok()) {
      result.errors.push_back(model.status());
      continue;
    }
    result.catalog.Add(*std::move(model));
  }
  return result;
}

absl::StatusOr<CatalogReadResult> ReadModelCatalog(const std::string& path, base::Env* env) {
  HL_ASSIGN_OR_RETURN(const std::string text, env->ReadFile(path));
  return ParseModelCatalog(text, internal::Basename(path));
}

std::string WriteModelCatalog(const scene::ModelCatalog& catalog) {
  rapidjson::Document doc(rapidjson::kObjectType);
  auto& alloc = doc.GetAllocator();
  for (const std::string& id : catalog.SortedIds()) {
    const scene::Model& m = *catalog.Find(id);
    JsonValue entry(rapidjson::kObjectType);
    entry.AddMember("category", internal::MakeString(m.category, alloc), alloc);
    entry.AddMember("bbox", internal::MakeAabb3(m.bbox, alloc), alloc);
    entry.AddMember("tier", internal::MakeString(scene::TierName(m.tier), alloc), alloc);
    entry.AddMember("dominant", JsonValue(m.dominant), alloc);
    doc.AddMember(internal::MakeString(id, alloc), std::move(entry), alloc);
  }
  return internal::ToJson(doc) + "\n";
}

}  // namespace hl::formats
