// Helpers of the engine's tests with a prior store.
#pragma once

#include <memory>

#include "core/corpus/corpus.h"
#include "core/priors/learn.h"
#include "store/prior_store.h"

namespace hl::layout::testing {

// An in-memory store holding `learned` and every model of `learn_corpus`'s catalog under version 1,
// published (its meta written), so reads see it. Fails the calling test when a write fails.
std::unique_ptr<store::PriorStore> StoreOfLearnedPriors(const corpus::Corpus& learn_corpus,
                                                        const priors::LearnedPriors& learned);

}  // namespace hl::layout::testing
