#include "vitrail/core/interrupt.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <ctime>
#include <cstdlib>
#include <string_view>

namespace vitrail::core {
namespace {

std::atomic<int> g_signal{0};
std::atomic<long long> g_first_ns{0};  // CLOCK_MONOTONIC of the first signal
// A signal within this time of the first is the same request delivered twice (timeout(1)
// signals the command and then its process group), not the user asking again.
constexpr long long kRepeat_ns = 500'000'000;
bool g_silent = false;  // an MPI rank other than 0: rank 0 says it for the job

extern "C" void on_signal(int sig) {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);  // async-signal-safe
    const long long now = static_cast<long long>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    int expected = 0;
    if (!g_signal.compare_exchange_strong(expected, sig)) {
        const long long first = g_first_ns.load();
        if (first == 0 || now - first < kRepeat_ns) return;
        // Second signal: leave at once with the conventional code.
        _exit(128 + sig);
    }
    g_first_ns.store(now);
    if (g_silent) return;
    static const char msg[] = "\nvitrail: interrupted: finishing the batch in flight (again to quit at once)\n";
    [[maybe_unused]] ssize_t n = write(STDERR_FILENO, msg, sizeof msg - 1);
}

}  // namespace

void install_interrupt_handlers() {
    // mpirun forwards SIGINT/SIGTERM to every rank: only rank 0 prints the line.
    const char* rank = std::getenv("OMPI_COMM_WORLD_RANK");
    g_silent = rank && std::string_view(rank) != "0";
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT);  // the handlers do not nest
    sigaddset(&sa.sa_mask, SIGTERM);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

bool interrupt_requested() { return g_signal.load(std::memory_order_relaxed) != 0; }
int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }
void request_interrupt(int signal_number) { g_signal.store(signal_number, std::memory_order_relaxed); }
void clear_interrupt() {
    g_signal.store(0, std::memory_order_relaxed);
    g_first_ns.store(0);
}
void throw_interrupted() {
    const int sig = interrupt_signal();
    throw Interrupted(sig > 0 ? sig : SIGTERM);
}

}  // namespace vitrail::core
