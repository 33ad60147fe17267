#pragma once
// The priority queue of loopy BP's residual schedule (Elidan, McGraw and
// Koller 2006, "Residual belief propagation").

#include <cstddef>
#include <utility>
#include <vector>

namespace pgm::detail {

// Indexed binary max-heap of message residuals; every message is always in it.
// The residual schedule of loopy BP (both engines) updates the message at the
// top and sets the keys of the messages that change with it.
class ResidualHeap {
 public:
  void reset(int m) {
    key_.assign(static_cast<std::size_t>(m), 0.0);
    heap_.resize(static_cast<std::size_t>(m));
    pos_.resize(static_cast<std::size_t>(m));
    for (int k = 0; k < m; ++k) {
      heap_[static_cast<std::size_t>(k)] = k;
      pos_[static_cast<std::size_t>(k)] = k;
    }
  }
  bool empty() const { return heap_.empty(); }
  int top() const { return heap_[0]; }
  double top_key() const { return heap_.empty() ? 0.0 : key_[static_cast<std::size_t>(heap_[0])]; }
  void set(int id, double key) {
    const double old = key_[static_cast<std::size_t>(id)];
    key_[static_cast<std::size_t>(id)] = key;
    const std::size_t p = pos_[static_cast<std::size_t>(id)];
    if (key > old) {
      up(p);
    } else {
      down(p);
    }
  }

 private:
  double k(std::size_t p) const { return key_[static_cast<std::size_t>(heap_[p])]; }
  void swap_at(std::size_t a, std::size_t b) {
    std::swap(heap_[a], heap_[b]);
    pos_[static_cast<std::size_t>(heap_[a])] = a;
    pos_[static_cast<std::size_t>(heap_[b])] = b;
  }
  void up(std::size_t p) {
    while (p > 0) {
      const std::size_t q = (p - 1) / 2;
      if (!(k(p) > k(q))) break;
      swap_at(p, q);
      p = q;
    }
  }
  void down(std::size_t p) {
    const std::size_t n = heap_.size();
    while (true) {
      const std::size_t l = 2 * p + 1;
      if (l >= n) break;
      std::size_t c = l;
      if (l + 1 < n && k(l + 1) > k(l)) c = l + 1;
      if (!(k(c) > k(p))) break;
      swap_at(p, c);
      p = c;
    }
  }
  std::vector<double> key_;
  std::vector<int> heap_;
  std::vector<std::size_t> pos_;
};

}  // namespace pgm::detail
