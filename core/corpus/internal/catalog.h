// Private to hl::corpus: the corpus catalog's categories and the style sets rooms draw from.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/scene/scene.h"

namespace hl::corpus::internal {

// Categories of the corpus catalog. The order is part of the catalog's definition.
enum Category : int {
  kDoubleBed,
  kSingleBed,
  kNightstand,
  kWardrobe,
  kDressingTable,
  kDressingStool,
  kBedBench,
  kDesk,
  kOfficeChair,
  kTableLamp,
  kLaptop,
  kBookshelf,
  kDiningTable,
  kDiningChair,
  kSideboard,
  kSofa,
  kArmchair,
  kCoffeeTable,
  kTvStand,
  kTv,
  kSideTable,
  kFloorLamp,
  kRug,
  kPicture,
  kMirror,
  kPlant,
  kKitchenCabinet,
  kFridge,
  kKitchenTable,
  kBarStool,
  kBathroomVanity,
  kToilet,
  kBathtub,
  kWashingMachine,
  kVase,
  kNumCategories
};

enum RoomType : int {
  kBedroom,
  kLivingRoom,
  kDiningRoom,
  kStudy,
  kKitchen,
  kBathroom,
  kNumRoomTypes
};

inline constexpr int kStylesPerRoomType = 6;

// One fixed model per category (nullptr: the style does not use it) plus the style's fixed
// arrangement parameters, so relative poses repeat across rooms of the style.
struct StyleSet {
  std::array<const scene::Model*, kNumCategories> model{};
  double gap_a = 0;  // first spacing parameter of the style's main group [m]
  double gap_b = 0;  // second spacing parameter [m]
  int variant = 0;   // arrangement variant (e.g. chairs at the table's ends)
};

// The catalog plus models by category and the style sets; built once, immutable (thread-safe).
struct CatalogData {
  scene::ModelCatalog catalog;
  std::array<std::vector<const scene::Model*>, kNumCategories> by_category;
  std::array<std::array<StyleSet, kStylesPerRoomType>, kNumRoomTypes> styles;
};

const CatalogData& GetCatalogData();
const char* RoomTypeName(RoomType type);
// Seats may tuck under tables and desks (an intended overlap).
bool IsSeat(const scene::Model& model);
bool IsTableLike(const scene::Model& model);

}  // namespace hl::corpus::internal
