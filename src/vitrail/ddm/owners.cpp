#include "vitrail/ddm/owners.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace vitrail::ddm {

int OwnerMap::owned(int rank) const {
    int n = 0;
    for (int k = 0; k < domains(); ++k) n += owns(k, rank) ? 1 : 0;
    return n;
}

OwnerMap round_robin_owners(int domains, int ranks) {
    if (domains < 0 || ranks < 1) throw std::invalid_argument("round_robin_owners: bad domains or ranks");
    OwnerMap m;
    m.first.resize(static_cast<size_t>(domains));
    m.second.assign(static_cast<size_t>(domains), -1);
    for (int k = 0; k < domains; ++k) m.first[k] = k % ranks;
    return m;
}

OwnerMap balanced_owners(std::span<const double> costs, int ranks, bool split, std::span<const int64_t> bytes,
                         int64_t cap) {
    if (ranks < 1) throw std::invalid_argument("balanced_owners: no rank");
    const int K = static_cast<int>(costs.size());
    const bool capped = cap > 0;
    if (capped && bytes.size() != costs.size()) throw std::invalid_argument("balanced_owners: a cap needs the bytes");
    const double total = std::accumulate(costs.begin(), costs.end(), 0.0);
    // Items: (cost, sub-domain, half); a split sub-domain's two halves follow each other.
    struct Item {
        double cost;
        int sd, half;
    };
    std::vector<Item> items;
    // A sub-domain costlier than a rank's mean share is split into two halves (when allowed).
    const auto hot = [&](int k) { return split && ranks > 1 && costs[k] > total / ranks; };
    // Under a cap, a second copy of a sub-model only where the ranks' room left after one copy
    // of every sub-model allows it (costliest first).
    int64_t spare = 0;
    std::vector<bool> may_split(static_cast<size_t>(K), true);
    if (capped) {
        spare = cap * ranks - std::accumulate(bytes.begin(), bytes.end(), int64_t{0});
        std::vector<int> order(static_cast<size_t>(K));
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return costs[a] > costs[b]; });
        for (int k : order) {
            may_split[k] = bytes[k] <= spare;
            if (may_split[k] && hot(k)) spare -= bytes[k];
        }
    }
    for (int k = 0; k < K; ++k) {
        if (hot(k) && may_split[k]) {
            items.push_back({costs[k] / 2, k, 0});
            items.push_back({costs[k] / 2, k, 1});
        } else {
            items.push_back({costs[k], k, 0});
        }
    }
    std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.cost > b.cost; });
    std::vector<double> load(static_cast<size_t>(ranks), 0.0);
    std::vector<int> count(static_cast<size_t>(ranks), 0);
    std::vector<int64_t> held(static_cast<size_t>(ranks), 0);
    OwnerMap m;
    m.first.assign(static_cast<size_t>(K), -1);
    m.second.assign(static_cast<size_t>(K), -1);
    const auto lighter = [&](int q, int r) {
        return r < 0 || load[q] < load[r] || (load[q] == load[r] && count[q] < count[r]);
    };
    for (const Item& it : items) {
        const int64_t b = capped ? bytes[it.sd] : 0;
        int r = -1;
        for (int q = 0; q < ranks; ++q) {
            if (it.half == 1 && m.first[it.sd] == q) continue;  // the two halves on different ranks
            if (capped && held[q] + b > cap) continue;
            if (lighter(q, r)) r = q;
        }
        if (r < 0 && it.half == 1) {
            // No room for a second copy of the sub-model: the first owner takes it whole.
            load[m.first[it.sd]] += it.cost;
            continue;
        }
        if (r < 0)  // fits nowhere: the rank holding the fewest bytes
            for (int q = 0; q < ranks; ++q)
                if (r < 0 || held[q] < held[r] || (held[q] == held[r] && lighter(q, r))) r = q;
        (it.half ? m.second : m.first)[it.sd] = r;
        load[r] += it.cost;
        held[r] += b;
        ++count[r];
    }
    return m;
}

int64_t owner_max_bytes(std::span<const int64_t> bytes, const OwnerMap& owners, int ranks) {
    if (owners.first.size() != bytes.size() || owners.second.size() != bytes.size())
        throw std::invalid_argument("owner_max_bytes: sizes differ");
    std::vector<int64_t> held(static_cast<size_t>(ranks), 0);
    for (size_t k = 0; k < bytes.size(); ++k) {
        held.at(static_cast<size_t>(owners.first[k])) += bytes[k];
        if (owners.second[k] >= 0) held.at(static_cast<size_t>(owners.second[k])) += bytes[k];
    }
    return held.empty() ? 0 : *std::max_element(held.begin(), held.end());
}

double owner_imbalance(std::span<const double> costs, const OwnerMap& owners, int ranks) {
    if (owners.first.size() != costs.size() || owners.second.size() != costs.size())
        throw std::invalid_argument("owner_imbalance: sizes differ");
    std::vector<double> load(static_cast<size_t>(ranks), 0.0);
    double sum = 0;
    for (size_t k = 0; k < costs.size(); ++k) {
        const int s = owners.second[k];
        load.at(static_cast<size_t>(owners.first[k])) += s < 0 ? costs[k] : costs[k] / 2;
        if (s >= 0) load.at(static_cast<size_t>(s)) += costs[k] / 2;
        sum += costs[k];
    }
    if (sum <= 0) return 1.0;
    return *std::max_element(load.begin(), load.end()) / (sum / ranks);
}

}  // namespace vitrail::ddm
