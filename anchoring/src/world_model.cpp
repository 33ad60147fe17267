#include "anchoring/world_model.hpp"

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
    if (find_symbol(symbol) < 0) return symbol;
  }
}

int WorldModel::add(Anchor anchor, int category_for_symbol) {
  if (anchor.symbol.empty()) {
    anchor.symbol = make_symbol(category_for_symbol);
  } else if (find_symbol(anchor.symbol) >= 0) {
    throw std::invalid_argument("world model: symbol \"" + anchor.symbol + "\" is already in use");
  }
  anchor.id = next_id_++;
  anchors_.push_back(std::move(anchor));
  return size() - 1;
}

void WorldModel::remove(int index) {
  anchors_.erase(anchors_.begin() + index);
}

int WorldModel::find_id(AnchorId id) const {
  for (int i = 0; i < size(); ++i) {
    if (anchors_[static_cast<std::size_t>(i)].id == id) return i;
  }
  return -1;
}

int WorldModel::find_symbol(std::string_view symbol) const {
  for (int i = 0; i < size(); ++i) {
    if (anchors_[static_cast<std::size_t>(i)].symbol == symbol) return i;
  }
  return -1;
}

}  // namespace anchoring
