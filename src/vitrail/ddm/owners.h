#pragma once
// Which MPI rank owns which sub-domain (docs/ddm.md, "Owners"): one map, owner[k] = the rank of
// sub-domain k, held by the session and identical on every rank (it is computed on every rank
// from the same figures, summed over the ranks). Ownership decides only who traces a
// sub-domain's records, never what they compute: the image does not depend on it.
#include <span>
#include <vector>

namespace vitrail::ddm {

// k % ranks: the map before any cost is known.
std::vector<int> round_robin_owners(int domains, int ranks);

// Greedy LPT (Graham 1969, "Bounds on multiprocessing timing anomalies", SIAM J. Appl. Math.
// 17(2), longest processing time first): the sub-domains in decreasing cost (equal costs: lower
// index first), each to the rank with the least cost so far (equal loads: fewer sub-domains, then lower rank). A
// function of (costs, ranks) alone, so every rank computes the same map. The largest load is at
// most the mean load plus the largest single cost, and at most (4/3 - 1/(3 ranks)) x the best
// possible assignment's.
std::vector<int> balanced_owners(std::span<const double> costs, int ranks);

// Largest per-rank sum of costs over the mean (1 when every cost is 0).
double owner_imbalance(std::span<const double> costs, std::span<const int> owners, int ranks);

}  // namespace vitrail::ddm
