# Sourced by scripts/sanitize.sh, scripts/tsan.sh and scripts/fuzz.sh: the sanitizers' run-time
# options. Every report ends the program with an error (no recovery: the builds also use
# -fno-sanitize-recover=all), so any finding fails its test or fuzz run.
sanitizers_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_init_order=1:check_initialization_order=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:abort_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
# Leaks of the Debian libraries: lsan.supp. OpenMPI's plug-ins leak about 116 KB at start-up
# and are unloaded before the leak check (no module to match): the mpirun of mpi/ runs the
# ranks without LeakSanitizer.
export PATH="$sanitizers_dir/mpi:$PATH"
export LSAN_OPTIONS="suppressions=$sanitizers_dir/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export TSAN_OPTIONS="halt_on_error=1:abort_on_error=1:second_deadlock_stack=1:suppressions=$sanitizers_dir/tsan.supp${TSAN_OPTIONS:+:$TSAN_OPTIONS}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
