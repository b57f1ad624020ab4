#pragma once
// Which MPI ranks own which sub-domain (docs/ddm.md, "Owners"): one map, held by the session and
// identical on every rank (it is computed on every rank from the same figures, summed over the
// ranks). A sub-domain has one owner, or two that split its queue (a hot sub-domain: each
// record handed to it from another rank goes to one of the two by a hash of its identity).
// Ownership decides only who traces a sub-domain's records, never what they compute: the image
// does not depend on it.
#include <cstdint>
#include <span>
#include <vector>

namespace vitrail::ddm {

struct OwnerMap {
    std::vector<int> first;   // sub-domain -> rank
    std::vector<int> second;  // sub-domain -> the second rank of a split sub-domain, or -1

    int domains() const { return static_cast<int>(first.size()); }
    bool owns(int sd, int rank) const { return first[sd] == rank || second[sd] == rank; }
    // The rank a record with this identity (pixel, sample, branch) goes to when handed to sd
    // from a rank that does not own it: the first owner, or for a split sub-domain one of the
    // two by a hash (half the records each, the same choice on every rank).
    int pick(int sd, uint32_t pixel, uint32_t sample, uint32_t branch) const {
        if (second[sd] < 0) return first[sd];
        uint32_t h = pixel * 0x9E3779B9u ^ sample * 0x85EBCA6Bu ^ branch * 0xC2B2AE35u;
        h ^= h >> 16;
        h *= 0x7FEB352Du;
        h ^= h >> 15;
        return (h & 1u) ? second[sd] : first[sd];
    }
    // Sub-domains rank owns (a split one counts for both of its owners).
    int owned(int rank) const;
    bool operator==(const OwnerMap&) const = default;
};

// k % ranks, one owner each: the map before any cost is known.
OwnerMap round_robin_owners(int domains, int ranks);

// Greedy LPT (Graham 1969, "Bounds on multiprocessing timing anomalies", SIAM J. Appl. Math.
// 17(2), longest processing time first) over the sub-domains' costs: in decreasing cost
// (equal costs: lower index first), each to the rank with the least cost so far (equal loads:
// fewer sub-domains, then lower rank). split: a sub-domain costlier than a rank's mean share
// (total / ranks) becomes two halves given to two different ranks. A function of (costs,
// ranks, split) alone, so every rank computes the same map. The largest load is at most the
// mean load plus the largest item (a half of a split sub-domain), and without split at most
// (4/3 - 1/(3 ranks)) x the best possible assignment's.
//
// With a memory cap (cap_bytes > 0, and bytes[k] each sub-domain's resident bytes): a rank
// holds the whole sub-model of every sub-domain it owns (both owners of a split one do), and
// an item goes to the least-loaded rank among those it fits on (held bytes + its sub-model
// <= cap); a hot sub-domain is split only when the room the ranks have beyond one copy of
// every sub-model (ranks x cap - all bytes) holds its second copy (costliest first), and a
// second half that then fits on no other rank joins the first owner;
// an item that fits nowhere goes to the rank holding the fewest bytes (ties: least loaded,
// then lower rank), so the cap is exceeded by as little as this greedy order allows. The map
// is then a function of (costs, ranks, split, bytes, cap).
OwnerMap balanced_owners(std::span<const double> costs, int ranks, bool split = true,
                         std::span<const int64_t> bytes = {}, int64_t cap_bytes = 0);

// Largest sum of the sub-models' bytes one rank holds under `owners` (a split sub-domain's on
// both of its owners).
int64_t owner_max_bytes(std::span<const int64_t> bytes, const OwnerMap& owners, int ranks);

// Largest per-rank sum of costs over the mean (1 when every cost is 0); a split sub-domain's
// cost counts half on each owner.
double owner_imbalance(std::span<const double> costs, const OwnerMap& owners, int ranks);

}  // namespace vitrail::ddm
