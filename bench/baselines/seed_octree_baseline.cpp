#include "baselines/seed_octree_baseline.hpp"

#include <octomap/OcTreeNode.h>
#include <octomap/OccupancyOcTreeBase.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <list>
#include <string>

namespace contactfuse::bench {
namespace {

struct SourceEntry {
  int source;
  double likelihood;
  double t_s;
};

struct Hypothesis {
  octomap::OcTreeKey key;
  std::vector<SourceEntry> entries;
  // The seed list element also carries force accumulators. None of the
  // benchmarked operations touch them; they stay so the element is as big as
  // the seed's and list traversal costs the same.
  double force_sum[3] = {0.0, 0.0, 0.0};
  std::size_t force_count = 0;
};

using HypothesisList = std::list<Hypothesis>;

// Leaf payload: an iterator into the hypothesis list (§4.6.3). `bound` is
// needed because a default std::list iterator is singular (it can't be
// compared or tested), and inner nodes share this node type.
class HypothesisNode : public octomap::OcTreeNode {
 public:
  HypothesisNode() = default;
  // OcTreeDataNode's copy constructor deep-copies children as the base type,
  // which would slice them; nothing here needs a copy, so forbid it.
  HypothesisNode(const HypothesisNode&) = delete;

  bool operator==(const HypothesisNode& rhs) const {
    return value == rhs.value && bound == rhs.bound && (!bound || it == rhs.it);
  }
  // expandNode() copies the parent into 8 children. A binding belongs to
  // exactly one voxel, so only the occupancy value is copied.
  void copyData(const HypothesisNode& from) { octomap::OcTreeNode::copyData(from); }

  // The tree needs this when removing the last child (see delete_leaf). The
  // friend grant on OcTreeDataNode doesn't pass to derived trees.
  void release_children_array() {
    delete[] children;
    children = nullptr;
  }

  HypothesisList::iterator it{};
  bool bound = false;
};

class HypothesisOcTree : public octomap::OccupancyOcTreeBase<HypothesisNode> {
 public:
  explicit HypothesisOcTree(double resolution) : octomap::OccupancyOcTreeBase<HypothesisNode>(resolution) {}
  HypothesisOcTree* create() const override { return new HypothesisOcTree(resolution); }
  std::string getTreeType() const override { return "HypothesisOcTree"; }
  // updateNode() prunes 8 equal siblings into their parent and deletes them.
  // That would destroy the leaves' iterators (search() would then hand back
  // the parent with child 0's payload), so collapsing is switched off.
  bool isNodeCollapsible(const HypothesisNode*) const override { return false; }

  // Stands in for deleteNode(key). OctoMap 1.9.7's deleteNodeRecurs deletes an
  // emptied inner node while its children[] array is still allocated. That
  // leaks, or aborts on ~OcTreeDataNode's assert in Debian's assert-enabled
  // liboctomap (upstream issues #283/#287, fix PR #288). Otherwise this does
  // what deleteNode does: drop the leaf and every ancestor left childless,
  // and refresh the occupancy of the lowest surviving ancestor. It also
  // frees the root, which deleteNode never does (issue #307).
  void delete_leaf(const octomap::OcTreeKey& key) {
    HypothesisNode* path[16];
    unsigned pos[16];
    HypothesisNode* node = root;
    if (node == nullptr) return;
    for (unsigned d = 0; d < tree_depth; ++d) {
      pos[d] = octomap::computeChildIdx(key, static_cast<int>(tree_depth - 1 - d));
      if (!nodeChildExists(node, pos[d])) return;  // no such leaf (never pruned here)
      path[d] = node;
      node = getNodeChild(node, pos[d]);
    }
    for (unsigned d = tree_depth; d-- > 0;) {
      deleteNodeChild(path[d], pos[d]);
      if (nodeHasChildren(path[d])) {
        path[d]->updateOccupancyChildren();
        return;
      }
      path[d]->release_children_array();  // now safe for deleteNodeChild/delete
    }
    delete root;
    root = nullptr;
    --tree_size;
    size_changed = true;
  }
};

}  // namespace

struct SeedOctreeIntegrator::Impl {
  explicit Impl(double v)
      : tree(v),
        // coordToKeyChecked casts floor(x / v) to int, which is UB for huge
        // or NaN x. This bound lies outside the tree anyway, so it only
        // weeds out those inputs before they get there.
        coord_limit(2.0 * 32768.0 * v) {}

  bool key_of(double x, double y, double z, octomap::OcTreeKey& key) const {
    if (!(std::abs(x) < coord_limit && std::abs(y) < coord_limit && std::abs(z) < coord_limit)) return false;
    return tree.coordToKeyChecked(x, y, z, key);
  }

  HypothesisOcTree tree;
  HypothesisList list;
  std::size_t rejected = 0;
  double coord_limit;
};

SeedOctreeIntegrator::SeedOctreeIntegrator(double voxel_size_m) : impl_(std::make_unique<Impl>(voxel_size_m)) {}

SeedOctreeIntegrator::~SeedOctreeIntegrator() = default;

void SeedOctreeIntegrator::add_cloud(const double* x, const double* y, const double* z, const double* likelihood,
                                     std::size_t n, int source, double t_s) {
  Impl& m = *impl_;
  for (std::size_t i = 0; i < n; ++i) {
    octomap::OcTreeKey key;
    if (!m.key_of(x[i], y[i], z[i], key)) {
      ++m.rejected;
      continue;
    }
    // Alg. 4.1: an occupied voxel means a hypothesis already exists there, so
    // fuse into it.
    HypothesisNode* leaf = m.tree.search(key);
    if (leaf != nullptr && leaf->bound) {
      auto& entries = leaf->it->entries;
      auto same =
          std::find_if(entries.begin(), entries.end(), [source](const SourceEntry& e) { return e.source == source; });
      if (same != entries.end()) {  // a source keeps only its newest evidence
        same->likelihood = likelihood[i];
        same->t_s = t_s;
      } else {
        entries.push_back({source, likelihood[i], t_s});
      }
      continue;
    }
    // Alg. 4.1, free voxel: mark it occupied, append, and index the new element.
    leaf = m.tree.updateNode(key, true);
    m.list.push_back(Hypothesis{key, {{source, likelihood[i], t_s}}});
    leaf->it = std::prev(m.list.end());
    leaf->bound = true;
  }
}

std::size_t SeedOctreeIntegrator::fused_above(double threshold, std::vector<double>& cx, std::vector<double>& cy,
                                              std::vector<double>& cz, std::vector<double>& h) const {
  cx.clear();
  cy.clear();
  cz.clear();
  h.clear();
  const Impl& m = *impl_;
  for (const Hypothesis& hyp : m.list) {  // the seed walks the list, not the tree
    double miss = 1.0;  // Eq. 4.14: H = 1 - prod_i (1 - l_i)
    for (const SourceEntry& e : hyp.entries) miss *= 1.0 - e.likelihood;
    const double fused = 1.0 - miss;
    if (fused < threshold) continue;
    cx.push_back(m.tree.keyToCoord(hyp.key[0]));  // voxel centre, in double
    cy.push_back(m.tree.keyToCoord(hyp.key[1]));
    cz.push_back(m.tree.keyToCoord(hyp.key[2]));
    h.push_back(fused);
  }
  return h.size();
}

void SeedOctreeIntegrator::expire(double now_s, double timeout_s) {
  Impl& m = *impl_;
  for (auto it = m.list.begin(); it != m.list.end();) {
    auto& entries = it->entries;
    entries.erase(
        std::remove_if(entries.begin(), entries.end(), [&](const SourceEntry& e) { return now_s - e.t_s > timeout_s; }),
        entries.end());
    if (entries.empty()) {
      m.tree.delete_leaf(it->key);
      it = m.list.erase(it);
    } else {
      ++it;
    }
  }
}

std::size_t SeedOctreeIntegrator::size() const { return impl_->list.size(); }

std::size_t SeedOctreeIntegrator::rejected() const { return impl_->rejected; }

}  // namespace contactfuse::bench
