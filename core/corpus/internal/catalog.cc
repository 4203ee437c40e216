#include "core/corpus/internal/catalog.h"

#include <cmath>

#include "absl/strings/str_format.h"
#include "core/base/random.h"

namespace hl::corpus::internal {
namespace {

using scene::Tier;

// Real-world size ranges per category [m]: width (local x), height (y), depth (local z; the
// front faces +z). Figures are typical retail dimensions of each kind of furniture.
struct CategorySpec {
  Category category;
  const char* name;
  int count;
  double w0, w1, h0, h1, d0, d1;
  Tier tier;
  bool dominant;
};

constexpr CategorySpec kSpecs[] = {
    {kDoubleBed, "double_bed", 6, 1.50, 1.90, 0.90, 1.15, 2.00, 2.20, Tier::kFloor, true},
    {kSingleBed, "single_bed", 5, 0.90, 1.20, 0.80, 1.00, 1.95, 2.10, Tier::kFloor, true},
    {kNightstand, "nightstand", 8, 0.40, 0.55, 0.45, 0.60, 0.35, 0.45, Tier::kFloor, false},
    {kWardrobe, "wardrobe", 6, 1.00, 2.00, 2.00, 2.30, 0.55, 0.62, Tier::kFloor, false},
    {kDressingTable, "dressing_table", 4, 0.90, 1.20, 0.74, 0.78, 0.40, 0.50, Tier::kFloor, true},
    {kDressingStool, "dressing_stool", 4, 0.40, 0.48, 0.42, 0.48, 0.32, 0.40, Tier::kFloor, false},
    {kBedBench, "bed_bench", 4, 1.00, 1.40, 0.42, 0.48, 0.38, 0.45, Tier::kFloor, false},
    {kDesk, "desk", 8, 1.00, 1.60, 0.73, 0.77, 0.55, 0.75, Tier::kFloor, true},
    {kOfficeChair, "office_chair", 6, 0.55, 0.66, 0.90, 1.15, 0.55, 0.65, Tier::kFloor, false},
    {kTableLamp, "table_lamp", 6, 0.20, 0.30, 0.35, 0.55, 0.20, 0.30, Tier::kSurface, false},
    {kLaptop, "laptop", 4, 0.31, 0.38, 0.20, 0.24, 0.22, 0.26, Tier::kSurface, false},
    {kBookshelf, "bookshelf", 6, 0.80, 1.20, 1.80, 2.00, 0.28, 0.38, Tier::kFloor, false},
    {kDiningTable, "dining_table", 6, 1.20, 1.80, 0.73, 0.77, 0.80, 0.95, Tier::kFloor, true},
    {kDiningChair, "dining_chair", 8, 0.42, 0.50, 0.80, 0.95, 0.48, 0.55, Tier::kFloor, false},
    {kSideboard, "sideboard", 5, 1.20, 1.80, 0.75, 0.90, 0.40, 0.50, Tier::kFloor, false},
    {kSofa, "sofa", 6, 1.90, 2.40, 0.78, 0.90, 0.85, 0.98, Tier::kFloor, true},
    {kArmchair, "armchair", 6, 0.72, 0.90, 0.80, 0.95, 0.75, 0.90, Tier::kFloor, false},
    {kCoffeeTable, "coffee_table", 6, 0.90, 1.30, 0.38, 0.46, 0.50, 0.70, Tier::kFloor, true},
    {kTvStand, "tv_stand", 5, 1.40, 2.00, 0.45, 0.55, 0.38, 0.48, Tier::kFloor, true},
    {kTv, "tv", 5, 0.95, 1.35, 0.62, 0.88, 0.18, 0.25, Tier::kSurface, false},
    {kSideTable, "side_table", 5, 0.40, 0.55, 0.50, 0.60, 0.40, 0.55, Tier::kFloor, false},
    {kFloorLamp, "floor_lamp", 5, 0.30, 0.45, 1.50, 1.80, 0.30, 0.45, Tier::kFloor, false},
    {kRug, "rug", 8, 1.60, 3.00, 0.01, 0.02, 1.20, 2.20, Tier::kRug, false},
    {kPicture, "picture", 8, 0.50, 1.20, 0.40, 0.90, 0.03, 0.04, Tier::kWall, false},
    {kMirror, "mirror", 4, 0.50, 0.80, 0.60, 0.90, 0.03, 0.03, Tier::kWall, false},
    {kPlant, "plant", 5, 0.35, 0.55, 0.80, 1.50, 0.35, 0.55, Tier::kFloor, false},
    {kKitchenCabinet, "kitchen_cabinet", 5, 1.80, 2.60, 0.88, 0.92, 0.58, 0.62, Tier::kFloor, true},
    {kFridge, "fridge", 4, 0.60, 0.90, 1.70, 1.90, 0.65, 0.75, Tier::kFloor, false},
    {kKitchenTable, "kitchen_table", 4, 0.80, 1.20, 0.73, 0.77, 0.60, 0.80, Tier::kFloor, true},
    {kBarStool, "bar_stool", 4, 0.38, 0.45, 0.65, 0.78, 0.38, 0.45, Tier::kFloor, false},
    {kBathroomVanity, "bathroom_vanity", 4, 0.60, 1.20, 0.82, 0.88, 0.45, 0.55, Tier::kFloor, true},
    {kToilet, "toilet", 4, 0.36, 0.42, 0.72, 0.80, 0.62, 0.72, Tier::kFloor, false},
    {kBathtub, "bathtub", 4, 1.50, 1.80, 0.55, 0.60, 0.70, 0.80, Tier::kFloor, false},
    {kWashingMachine, "washing_machine", 3, 0.59, 0.61, 0.84, 0.86, 0.55, 0.62, Tier::kFloor,
     false},
    {kVase, "vase", 4, 0.15, 0.25, 0.25, 0.45, 0.15, 0.25, Tier::kSurface, false},
};
static_assert(sizeof(kSpecs) / sizeof(kSpecs[0]) == kNumCategories);

double RoundCm(double v) { return std::round(v * 100) / 100; }

// Categories each room type's styles use.
std::vector<Category> StyleCategories(RoomType type, int style) {
  switch (type) {
    case kBedroom:
      return {style % 3 == 2 ? kSingleBed : kDoubleBed,
              kNightstand,
              kTableLamp,
              kRug,
              kPicture,
              kWardrobe,
              kBedBench,
              kDressingTable,
              kDressingStool,
              kMirror,
              kPlant};
    case kLivingRoom:
      return {kSofa,    kCoffeeTable, kRug,     kArmchair,  kSideTable, kTableLamp,
              kTvStand, kTv,          kPicture, kFloorLamp, kBookshelf, kPlant};
    case kDiningRoom:
      return {kDiningTable, kDiningChair, kRug, kVase, kSideboard, kPicture, kPlant};
    case kStudy:
      return {kDesk,     kOfficeChair, kLaptop,  kTableLamp, kBookshelf,
              kArmchair, kFloorLamp,   kPicture, kPlant};
    case kKitchen:
      return {kKitchenCabinet, kFridge, kKitchenTable, kBarStool, kVase, kPicture, kPlant};
    case kBathroom:
      return {kBathroomVanity, kMirror, kToilet, kBathtub, kWashingMachine, kPlant};
    case kNumRoomTypes:
      break;
  }
  return {};
}

CatalogData* BuildCatalogData() {
  auto* data = new CatalogData();
  base::Rng rng(base::HashString("hyperlayout corpus catalog v1"));
  for (const CategorySpec& spec : kSpecs) {
    for (int i = 0; i < spec.count; ++i) {
      // Spread the models over the size ranges (widths in order, heights and depths permuted)
      // with a little jitter so no two models share a size.
      const double n = std::max(1, spec.count - 1);
      const double tw = i / n;
      const double th = ((i * 3 + 1) % spec.count) / n;
      const double td = ((i * 5 + 2) % spec.count) / n;
      auto pick = [&](double lo, double hi, double t) {
        return RoundCm(std::clamp(lo + (hi - lo) * t + rng.Uniform(-0.02, 0.02), lo, hi));
      };
      const double w = pick(spec.w0, spec.w1, tw);
      const double h = pick(spec.h0, spec.h1, th);
      const double d = pick(spec.d0, spec.d1, td);
      scene::Model model;
      model.id = absl::StrFormat("%s_%02d", spec.name, i + 1);
      model.category = spec.name;
      model.bbox = scene::Aabb3{{-w / 2, 0, -d / 2}, {w / 2, h, d / 2}};
      model.tier = spec.tier;
      model.dominant = spec.dominant;
      data->catalog.Add(model);
    }
  }
  for (const CategorySpec& spec : kSpecs) {
    for (int i = 0; i < spec.count; ++i) {
      data->by_category[spec.category].push_back(
          data->catalog.Find(absl::StrFormat("%s_%02d", spec.name, i + 1)));
    }
  }
  // Each style takes the next model of each category it uses, round robin over all styles, so
  // every model appears in some style and styles differ.
  std::array<int, kNumCategories> next{};
  for (int type = 0; type < kNumRoomTypes; ++type) {
    for (int s = 0; s < kStylesPerRoomType; ++s) {
      StyleSet& style = data->styles[type][s];
      for (Category c : StyleCategories(static_cast<RoomType>(type), s)) {
        const auto& models = data->by_category[c];
        style.model[c] = models[next[c]++ % models.size()];
      }
      style.gap_a = rng.Uniform(0, 1);
      style.gap_b = rng.Uniform(0, 1);
      style.variant = static_cast<int>(rng.Below(2));
    }
  }
  return data;
}

}  // namespace

const CatalogData& GetCatalogData() {
  static const CatalogData* data = BuildCatalogData();
  return *data;
}

const char* RoomTypeName(RoomType type) {
  switch (type) {
    case kBedroom:
      return "Bedroom";
    case kLivingRoom:
      return "LivingRoom";
    case kDiningRoom:
      return "DiningRoom";
    case kStudy:
      return "Study";
    case kKitchen:
      return "Kitchen";
    case kBathroom:
      return "Bathroom";
    case kNumRoomTypes:
      break;
  }
  return "";
}

bool IsSeat(const scene::Model& model) {
  return model.category == "dining_chair" || model.category == "office_chair" ||
         model.category == "dressing_stool" || model.category == "bar_stool";
}

bool IsTableLike(const scene::Model& model) {
  return model.category == "dining_table" || model.category == "desk" ||
         model.category == "dressing_table" || model.category == "kitchen_table";
}

}  // namespace hl::corpus::internal
