#include "vitrail/core/interrupt.h"

#include <unistd.h>

#include <atomic>
#include <csignal>

namespace vitrail::core {
namespace {

std::atomic<int> g_signal{0};

extern "C" void on_signal(int sig) {
    int expected = 0;
    if (!g_signal.compare_exchange_strong(expected, sig)) {
        // Second signal: leave at once with the conventional code.
        _exit(128 + sig);
    }
    static const char msg[] = "\nvitrail: interrupted: finishing the batch in flight (again to quit at once)\n";
    [[maybe_unused]] ssize_t n = write(STDERR_FILENO, msg, sizeof msg - 1);
}

}  // namespace

void install_interrupt_handlers() {
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

bool interrupt_requested() { return g_signal.load(std::memory_order_relaxed) != 0; }
int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }
void request_interrupt(int signal_number) { g_signal.store(signal_number, std::memory_order_relaxed); }
void clear_interrupt() { g_signal.store(0, std::memory_order_relaxed); }

}  // namespace vitrail::core
