#pragma once
// The world model: every anchor the system currently knows (Section 4.2), in
// contiguous storage, with symbols generated like the paper's "mug1".

#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "anchoring/anchor.hpp"

namespace anchoring {

class WorldModel {
 public:
  WorldModel() = default;
  /// `categories` names the classes; symbols of new anchors are built from them.
  explicit WorldModel(std::vector<std::string> categories);

  const std::vector<std::string>& categories() const { return categories_; }
  int num_categories() const { return static_cast<int>(categories_.size()); }

  /// Adds an anchor and returns its index. Assigns a fresh id. When the
  /// anchor's symbol is empty it gets one made from the category name of
  /// `category_for_symbol` (or "object" when out of range) and a per-category
  /// counter starting at 1: "mug1", "mug2", ... Throws std::invalid_argument
  /// when a given symbol is already in use.
  int add(Anchor anchor, int category_for_symbol);
  /// Removes the anchor at `index`; the order of the remaining anchors is kept.
  void remove(int index);

  int size() const { return static_cast<int>(anchors_.size()); }
  bool empty() const { return anchors_.empty(); }
  Anchor& operator[](int i) { return anchors_[static_cast<std::size_t>(i)]; }
  const Anchor& operator[](int i) const { return anchors_[static_cast<std::size_t>(i)]; }
  /// Mutable access to the anchors' state; an anchor's id and symbol must
  /// not be changed through it (the model indexes both).
  std::vector<Anchor>& anchors() { return anchors_; }
  const std::vector<Anchor>& anchors() const { return anchors_; }

  /// Index of the anchor with this id, -1 when none. Anchors are kept in
  /// increasing id order, so this is a binary search.
  int find_id(AnchorId id) const;
  /// Index of the anchor with this symbol, -1 when none (linear scan; for the
  /// boundary, not for inner loops).
  int find_symbol(std::string_view symbol) const;
  /// Whether an anchor has this symbol (a hash lookup).
  bool has_symbol(const std::string& symbol) const { return symbols_.count(symbol) != 0; }

 private:
  std::string make_symbol(int category);

  std::vector<std::string> categories_;
  std::vector<Anchor> anchors_;
  std::unordered_set<std::string> symbols_;
  std::vector<int> symbol_counters_;  // one per category, plus one for "object"
  AnchorId next_id_ = 0;
};

}  // namespace anchoring
