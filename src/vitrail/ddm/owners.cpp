#include "vitrail/ddm/owners.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace vitrail::ddm {

std::vector<int> round_robin_owners(int domains, int ranks) {
    if (domains < 0 || ranks < 1) throw std::invalid_argument("round_robin_owners: bad domains or ranks");
    std::vector<int> owners(static_cast<size_t>(domains));
    for (int k = 0; k < domains; ++k) owners[k] = k % ranks;
    return owners;
}

std::vector<int> balanced_owners(std::span<const double> costs, int ranks) {
    if (ranks < 1) throw std::invalid_argument("balanced_owners: no rank");
    const int K = static_cast<int>(costs.size());
    std::vector<int> order(static_cast<size_t>(K));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return costs[a] > costs[b]; });
    std::vector<double> load(static_cast<size_t>(ranks), 0.0);
    std::vector<int> count(static_cast<size_t>(ranks), 0), owners(static_cast<size_t>(K), 0);
    for (int k : order) {
        int r = 0;
        for (int q = 1; q < ranks; ++q)
            if (load[q] < load[r] || (load[q] == load[r] && count[q] < count[r])) r = q;
        owners[k] = r;
        load[r] += costs[k];
        ++count[r];
    }
    return owners;
}

double owner_imbalance(std::span<const double> costs, std::span<const int> owners, int ranks) {
    if (owners.size() != costs.size()) throw std::invalid_argument("owner_imbalance: sizes differ");
    std::vector<double> load(static_cast<size_t>(ranks), 0.0);
    double sum = 0;
    for (size_t k = 0; k < costs.size(); ++k) load.at(static_cast<size_t>(owners[k])) += costs[k], sum += costs[k];
    if (sum <= 0) return 1.0;
    return *std::max_element(load.begin(), load.end()) / (sum / ranks);
}

}  // namespace vitrail::ddm
