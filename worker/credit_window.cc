#include "worker/credit_window.h"

#include <algorithm>

namespace hl::worker {

CreditWindow::CreditWindow(int slots, int prefetch)
    : capacity_(std::max(1, slots) + std::max(0, prefetch)) {}

int CreditWindow::Reset() {
  held_ = 0;
  return capacity_;
}

bool CreditWindow::Accept() {
  if (held_ >= capacity_) return false;
  ++held_;
  return true;
}

int CreditWindow::Release() {
  if (held_ == 0) return 0;
  --held_;
  return 1;
}

}  // namespace hl::worker
