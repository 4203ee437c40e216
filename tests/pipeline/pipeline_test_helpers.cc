#include "tests/pipeline/pipeline_test_helpers.h"

#include <gtest/gtest.h>

#include <string>

namespace hl::layout::testing {

std::unique_ptr<store::PriorStore> StoreOfLearnedPriors(const corpus::Corpus& learn_corpus,
                                                        const priors::LearnedPriors& learned) {
  store::WriteBatch batch;
  batch.version = 1;
  for (const std::string& id : learn_corpus.catalog.SortedIds()) {
    batch.models.push_back(*learn_corpus.catalog.Find(id));
  }
  batch.pairwise = learned.pairwise;
  batch.chains = learned.chains;
  batch.walls = learned.wall;
  std::unique_ptr<store::PriorStore> s = store::NewMemoryStore();
  EXPECT_TRUE(s->Write(batch).ok());
  EXPECT_TRUE(s->PutMeta({1, "learned in the test", ""}).ok());  // readers see version 1
  return s;
}

}  // namespace hl::layout::testing
