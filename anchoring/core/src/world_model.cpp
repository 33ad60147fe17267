#include "anchoring/world_model.hpp"

#include <algorithm>
#include <stdexcept>

namespace anchoring {

WorldModel::WorldModel(std::vector<std::string> categories)
    : categories_(std::move(categories)), symbol_counters_(categories_.size() + 1, 0) {}

std::string WorldModel::make_symbol(int category) {
  if (symbol_counters_.size() != categories_.size() + 1) {
    symbol_counters_.assign(categories_.size() + 1, 0);
  }
  const bool known = category >= 0 && category < num_categories();
  const std::size_t slot = known ? static_cast<std::size_t>(category) : categories_.size();
  const std::string base = known ? categories_[slot] : std::string("object");
  for (;;) {
    std::string symbol = base + std::to_string(++symbol_counters_[slot]);
    if (!has_symbol(symbol)) return symbol;
  }
}

int WorldModel::add(Anchor anchor, int category_for_symbol) {
  if (anchor.symbol.empty()) {
    anchor.symbol = make_symbol(category_for_symbol);
  } else if (has_symbol(anchor.symbol)) {
    throw std::invalid_argument("world model: symbol \"" + anchor.symbol + "\" is already in use");
  }
  anchor.id = next_id_++;
  symbols_.insert(anchor.symbol);
  anchors_.push_back(std::move(anchor));
  return size() - 1;
}

void WorldModel::remove(int index) {
  symbols_.erase(anchors_[static_cast<std::size_t>(index)].symbol);
  anchors_.erase(anchors_.begin() + index);
}

int WorldModel::find_id(AnchorId id) const {
  // Ids are unique and increasing along the anchors, so the anchor of `id`
  // is at most id - (first id) entries in; where none was removed before it
  // it is exactly there (the usual case), else the binary search finds it.
  if (!anchors_.empty() && id >= anchors_.front().id) {
    const auto guess = static_cast<std::size_t>(id - anchors_.front().id);
    if (guess < anchors_.size() && anchors_[guess].id == id) return static_cast<int>(guess);
  }
  const auto it =
      std::lower_bound(anchors_.begin(), anchors_.end(), id, [](const Anchor& a, AnchorId v) { return a.id < v; });
  return it != anchors_.end() && it->id == id ? static_cast<int>(it - anchors_.begin()) : -1;
}

int WorldModel::find_symbol(std::string_view symbol) const {
  for (int i = 0; i < size(); ++i) {
    if (anchors_[static_cast<std::size_t>(i)].symbol == symbol) return i;
  }
  return -1;
}

}  // namespace anchoring
