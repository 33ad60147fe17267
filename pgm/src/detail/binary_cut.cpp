#include "binary_cut.hpp"

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <limits>

namespace pgm::detail {

namespace {

constexpr long kNoDistance = std::numeric_limits<long>::max();

inline std::size_t at(int i) { return static_cast<std::size_t>(i); }

}  // namespace

void BinaryCut::reset(int num_nodes) {
  unary_.assign(static_cast<std::size_t>(num_nodes), 0.0);
  arcs_.clear();
  constant_ = 0.0;
}

void BinaryCut::reserve(int num_nodes, int num_pairs) {
  const auto n = static_cast<std::size_t>(num_nodes);
  const auto arcs = 2 * (n + static_cast<std::size_t>(num_pairs));
  const auto vertices = n + 2;
  unary_.reserve(n);
  arcs_.reserve(static_cast<std::size_t>(num_pairs));
  for (auto* v : {&first_, &cursor_}) v->reserve(vertices + 1);
  for (auto* v : {&sequence_tail_, &sequence_head_, &position_, &tail_, &head_, &reverse_}) v->reserve(arcs);
  sequence_capacity_.reserve(arcs);
  residual_.reserve(arcs);
  tree_.reserve(vertices);
  for (auto* v : {&parent_, &active_, &child_orphans_, &orphans_}) v->reserve(vertices);
  has_parent_.reserve(vertices);
  in_active_.reserve(vertices);
  dist_.reserve(vertices);
  time_.reserve(vertices);
}

void BinaryCut::add_unary(int v, double e0, double e1) {
  constant_ += e0;
  unary_[static_cast<std::size_t>(v)] += e1 - e0;
}

double BinaryCut::add_pairwise(int i, int j, double e00, double e01, double e10, double e11, Keep keep) {
  assert(i != j);
  double raised = 0.0;
  const double excess = submodularity_excess(e00, e01, e10, e11);
  if (excess > 0.0) {
    raised = excess;
    if (keep == Keep::k01) {
      e10 += excess;
    } else if (keep == Keep::k10) {
      e01 += excess;
    } else {
      e01 += 0.5 * excess;
      e10 = e00 + e11 - e01;
    }
  }
  // E = e00 + (e10 - e00) x_i + (e11 - e10) x_j + (e01 + e10 - e00 - e11)(1 - x_i) x_j
  constant_ += e00;
  unary_[static_cast<std::size_t>(i)] += e10 - e00;
  unary_[static_cast<std::size_t>(j)] += e11 - e10;
  const double lambda = e01 + e10 - e00 - e11;
  if (lambda > 0.0) arcs_.push_back({i, j, lambda});
  return raised;
}

// The arcs in the order Boost's adjacency_list received them (each with its
// reverse of capacity 0 right after it), sorted stably by tail into CSR: the
// out-arcs of every vertex come in the order in which they were added, which
// is the order the algorithm visits them in.
void BinaryCut::build_graph() {
  const int n = num_nodes();
  source_ = n;
  sink_ = n + 1;
  const int num_vertices = n + 2;
  sequence_tail_.clear();
  sequence_head_.clear();
  sequence_capacity_.clear();
  const auto add_pair = [&](int a, int b, double capacity) {
    sequence_tail_.push_back(a);
    sequence_head_.push_back(b);
    sequence_capacity_.push_back(capacity);
    sequence_tail_.push_back(b);
    sequence_head_.push_back(a);
    sequence_capacity_.push_back(0.0);
  };
  for (int v = 0; v < n; ++v) {
    const double u = unary_[at(v)];
    if (u > 0.0) {
      add_pair(source_, v, u);  // cut when v is on the sink side (x = 1)
    } else if (u < 0.0) {
      add_pair(v, sink_, -u);  // cut when v is on the source side (x = 0)
    }
  }
  for (const Arc& a : arcs_) add_pair(a.i, a.j, a.capacity);

  const std::size_t m = sequence_tail_.size();
  first_.assign(at(num_vertices) + 1, 0);
  for (std::size_t k = 0; k < m; ++k) ++first_[at(sequence_tail_[k]) + 1];
  for (int v = 0; v < num_vertices; ++v) first_[at(v) + 1] += first_[at(v)];
  cursor_.assign(first_.begin(), first_.end() - 1);
  position_.resize(m);
  for (std::size_t k = 0; k < m; ++k) position_[k] = cursor_[at(sequence_tail_[k])]++;
  tail_.resize(m);
  head_.resize(m);
  reverse_.resize(m);
  residual_.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    const auto p = at(position_[k]);
    tail_[p] = sequence_tail_[k];
    head_[p] = sequence_head_[k];
    residual_[p] = sequence_capacity_[k];
    reverse_[p] = position_[k ^ 1];
  }

  const auto nv = at(num_vertices);
  tree_.assign(nv, kFree);
  parent_.assign(nv, -1);
  has_parent_.assign(nv, 0);
  in_active_.assign(nv, 0);
  dist_.assign(nv, 0);
  time_.assign(nv, 0);
  active_.resize(nv);
  child_orphans_.resize(nv);
  orphans_.clear();
  active_head_ = active_size_ = 0;
  child_head_ = child_size_ = 0;
  tree_[at(source_)] = kSourceTree;
  tree_[at(sink_)] = kSinkTree;
  time_[at(source_)] = 1;
  time_[at(sink_)] = 1;
  flow_ = 0.0;
  clock_ = 1;
  last_grow_vertex_ = -1;
  last_grow_arc_ = 0;
}

double BinaryCut::max_flow() {
  augment_direct_paths();
  while (true) {
    const int e = grow();
    if (e < 0) break;
    ++clock_;
    augment(e);
    adopt();
  }
  return flow_;
}

void BinaryCut::augment_direct_paths() {
  for (int a = first_[at(source_)]; a < first_[at(source_) + 1]; ++a) {
    const int v = head_[at(a)];
    if (v == sink_) {
      flow_ += residual_[at(a)];
      residual_[at(a)] = 0.0;
      continue;
    }
    int to_sink = -1;
    for (int b = first_[at(v)]; b < first_[at(v) + 1]; ++b) {
      if (head_[at(b)] == sink_) {
        to_sink = b;
        break;
      }
    }
    if (to_sink >= 0) {
      const double from_source_cap = residual_[at(a)];
      const double to_sink_cap = residual_[at(to_sink)];
      if (from_source_cap > to_sink_cap) {
        tree_[at(v)] = kSourceTree;
        add_active_node(v);
        set_parent(v, a);
        dist_[at(v)] = 1;
        time_[at(v)] = 1;
        residual_[at(a)] -= to_sink_cap;
        residual_[at(to_sink)] = 0.0;
        flow_ += to_sink_cap;
      } else if (to_sink_cap > 0) {
        tree_[at(v)] = kSinkTree;
        add_active_node(v);
        set_parent(v, to_sink);
        dist_[at(v)] = 1;
        time_[at(v)] = 1;
        residual_[at(to_sink)] -= from_source_cap;
        residual_[at(a)] = 0.0;
        flow_ += from_source_cap;
      }
    } else if (residual_[at(a)] != 0.0) {
      tree_[at(v)] = kSourceTree;
      set_parent(v, a);
      dist_[at(v)] = 1;
      time_[at(v)] = 1;
      add_active_node(v);
    }
  }
  for (int a = first_[at(sink_)]; a < first_[at(sink_) + 1]; ++a) {
    const int to_sink = reverse_[at(a)];
    const int v = tail_[at(to_sink)];
    if (residual_[at(to_sink)] != 0.0) {
      tree_[at(v)] = kSinkTree;
      set_parent(v, to_sink);
      dist_[at(v)] = 1;
      time_[at(v)] = 1;
      add_active_node(v);
    }
  }
}

int BinaryCut::grow() {
  assert(orphans_.empty());
  int v;
  while ((v = next_active_node()) >= 0) {
    if (v != last_grow_vertex_) {
      last_grow_vertex_ = v;
      last_grow_arc_ = first_[at(v)];
    }
    const int end = first_[at(v) + 1];
    if (tree_[at(v)] == kSourceTree) {
      for (; last_grow_arc_ < end; ++last_grow_arc_) {
        const int e = last_grow_arc_;
        if (residual_[at(e)] > 0) {
          const int o = head_[at(e)];
          if (tree_[at(o)] == kFree) {
            tree_[at(o)] = kSourceTree;
            set_parent(o, e);
            dist_[at(o)] = dist_[at(v)] + 1;
            time_[at(o)] = time_[at(v)];
            add_active_node(o);
          } else if (tree_[at(o)] == kSourceTree) {
            if (is_closer_to_terminal(v, o)) {
              set_parent(o, e);
              dist_[at(o)] = dist_[at(v)] + 1;
              time_[at(o)] = time_[at(v)];
            }
          } else {
            return e;
          }
        }
      }
    } else {
      assert(tree_[at(v)] == kSinkTree);
      for (; last_grow_arc_ < end; ++last_grow_arc_) {
        const int e = reverse_[at(last_grow_arc_)];
        if (residual_[at(e)] > 0) {
          const int o = tail_[at(e)];
          if (tree_[at(o)] == kFree) {
            tree_[at(o)] = kSinkTree;
            set_parent(o, e);
            add_active_node(o);
            dist_[at(o)] = dist_[at(v)] + 1;
            time_[at(o)] = time_[at(v)];
          } else if (tree_[at(o)] == kSinkTree) {
            if (is_closer_to_terminal(v, o)) {
              set_parent(o, e);
              dist_[at(o)] = dist_[at(v)] + 1;
              time_[at(o)] = time_[at(v)];
            }
          } else {
            return e;
          }
        }
      }
    }
    finish_node(v);
  }
  return -1;
}

void BinaryCut::augment(int e) {
  assert(orphans_.empty());
  double bottleneck = residual_[at(e)];
  for (int v = tail_[at(e)]; v != source_;) {
    const int pred = parent_[at(v)];
    bottleneck = std::min(bottleneck, residual_[at(pred)]);
    v = tail_[at(pred)];
  }
  for (int v = head_[at(e)]; v != sink_;) {
    const int pred = parent_[at(v)];
    bottleneck = std::min(bottleneck, residual_[at(pred)]);
    v = head_[at(pred)];
  }
  residual_[at(e)] -= bottleneck;
  residual_[at(reverse_[at(e)])] += bottleneck;
  // Orphans go on a stack: Boost pushes them to the front of a list and pops
  // them from the front.
  for (int v = tail_[at(e)]; v != source_;) {
    const int pred = parent_[at(v)];
    residual_[at(pred)] -= bottleneck;
    residual_[at(reverse_[at(pred)])] += bottleneck;
    if (residual_[at(pred)] == 0) {
      has_parent_[at(v)] = 0;
      orphans_.push_back(v);
    }
    v = tail_[at(pred)];
  }
  for (int v = head_[at(e)]; v != sink_;) {
    const int pred = parent_[at(v)];
    residual_[at(pred)] -= bottleneck;
    residual_[at(reverse_[at(pred)])] += bottleneck;
    if (residual_[at(pred)] == 0) {
      has_parent_[at(v)] = 0;
      orphans_.push_back(v);
    }
    v = head_[at(pred)];
  }
  flow_ += bottleneck;
}

void BinaryCut::adopt() {
  const std::size_t ring = child_orphans_.size();
  const auto push_child = [&](int v) {
    assert(child_size_ < ring);
    child_orphans_[(child_head_ + child_size_++) % ring] = v;
  };
  while (!orphans_.empty() || child_size_ > 0) {
    int v;
    if (child_size_ == 0) {
      v = orphans_.back();
      orphans_.pop_back();
    } else {
      v = child_orphans_[child_head_];
      child_head_ = (child_head_ + 1) % ring;
      --child_size_;
    }
    long min_distance = kNoDistance;
    int new_parent = -1;
    if (tree_[at(v)] == kSourceTree) {
      for (int a = first_[at(v)]; a < first_[at(v) + 1]; ++a) {
        const int in = reverse_[at(a)];
        if (residual_[at(in)] > 0) {
          const int o = tail_[at(in)];
          if (tree_[at(o)] == kSourceTree && has_source_connect(o)) {
            if (dist_[at(o)] < min_distance) {
              min_distance = dist_[at(o)];
              new_parent = in;
            }
          }
        }
      }
      if (min_distance != kNoDistance) {
        set_parent(v, new_parent);
        dist_[at(v)] = min_distance + 1;
        time_[at(v)] = clock_;
      } else {
        time_[at(v)] = 0;
        for (int a = first_[at(v)]; a < first_[at(v) + 1]; ++a) {
          const int in = reverse_[at(a)];
          const int o = tail_[at(in)];
          if (tree_[at(o)] == kSourceTree && o != source_) {
            if (residual_[at(in)] > 0) add_active_node(o);
            if (has_parent_[at(o)] && tail_[at(parent_[at(o)])] == v) {
              has_parent_[at(o)] = 0;
              push_child(o);
            }
          }
        }
        tree_[at(v)] = kFree;
      }
    } else {
      assert(tree_[at(v)] == kSinkTree);
      for (int a = first_[at(v)]; a < first_[at(v) + 1]; ++a) {
        if (residual_[at(a)] > 0) {
          const int o = head_[at(a)];
          if (tree_[at(o)] == kSinkTree && has_sink_connect(o)) {
            if (dist_[at(o)] < min_distance) {
              min_distance = dist_[at(o)];
              new_parent = a;
            }
          }
        }
      }
      if (min_distance != kNoDistance) {
        set_parent(v, new_parent);
        dist_[at(v)] = min_distance + 1;
        time_[at(v)] = clock_;
      } else {
        time_[at(v)] = 0;
        for (int a = first_[at(v)]; a < first_[at(v) + 1]; ++a) {
          const int o = head_[at(a)];
          if (tree_[at(o)] == kSinkTree && o != sink_) {
            if (residual_[at(a)] > 0) add_active_node(o);
            if (has_parent_[at(o)] && head_[at(parent_[at(o)])] == v) {
              has_parent_[at(o)] = 0;
              push_child(o);
            }
          }
        }
        tree_[at(v)] = kFree;
      }
    }
  }
}

int BinaryCut::next_active_node() {
  const std::size_t ring = active_.size();
  while (true) {
    if (active_size_ == 0) return -1;
    const int v = active_[active_head_];
    if (!has_parent_[at(v)] && v != source_ && v != sink_) {
      active_head_ = (active_head_ + 1) % ring;
      --active_size_;
      in_active_[at(v)] = 0;
    } else {
      return v;
    }
  }
}

void BinaryCut::add_active_node(int v) {
  assert(tree_[at(v)] != kFree);
  if (in_active_[at(v)]) {
    if (last_grow_vertex_ == v) last_grow_vertex_ = -1;
    return;
  }
  in_active_[at(v)] = 1;
  assert(active_size_ < active_.size());
  active_[(active_head_ + active_size_++) % active_.size()] = v;
}

void BinaryCut::finish_node(int v) {
  assert(active_size_ > 0 && active_[active_head_] == v);
  (void)v;
  active_head_ = (active_head_ + 1) % active_.size();
  --active_size_;
  in_active_[at(v)] = 0;
  last_grow_vertex_ = -1;
}

bool BinaryCut::has_source_connect(int v) {
  long distance = 0;
  int u = v;
  while (true) {
    if (time_[at(u)] == clock_) {
      distance += dist_[at(u)];
      break;
    }
    if (u == source_) {
      time_[at(source_)] = clock_;
      break;
    }
    if (!has_parent_[at(u)]) return false;
    u = tail_[at(parent_[at(u)])];
    ++distance;
  }
  for (u = v; time_[at(u)] != clock_; u = tail_[at(parent_[at(u)])]) {
    dist_[at(u)] = distance--;
    time_[at(u)] = clock_;
  }
  return true;
}

bool BinaryCut::has_sink_connect(int v) {
  long distance = 0;
  int u = v;
  while (true) {
    if (time_[at(u)] == clock_) {
      distance += dist_[at(u)];
      break;
    }
    if (u == sink_) {
      time_[at(sink_)] = clock_;
      break;
    }
    if (!has_parent_[at(u)]) return false;
    u = head_[at(parent_[at(u)])];
    ++distance;
  }
  for (u = v; time_[at(u)] != clock_; u = head_[at(parent_[at(u)])]) {
    dist_[at(u)] = distance--;
    time_[at(u)] = clock_;
  }
  return true;
}

double BinaryCut::minimise(std::vector<int>& labels) {
  const std::size_t n = unary_.size();
  labels.assign(n, 0);
  double value = constant_;
  for (std::size_t v = 0; v < n; ++v) {
    if (unary_[v] < 0.0) value += unary_[v];  // u x = u + (-u)(1 - x)
  }
  build_graph();
  const double flow = max_flow();
  // The source side of the minimum cut is the search tree grown from s.
  for (std::size_t v = 0; v < n; ++v) labels[v] = tree_[v] == kSourceTree ? 0 : 1;
  return value + flow;
}

}  // namespace pgm::detail
