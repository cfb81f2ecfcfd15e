# Why each surviving mutant of `make mutation` survives, keyed by the mutant's name as
# `mutmut results` prints it (module.function__mutmut_N). tools/mutation.py puts each one
# beside its name in docs/testing.md's generated survivor list; a survivor missing here is
# shown there as **unexplained**. Names follow the source: when a module changes, its
# mutants are renumbered, and the explanations must be read again against `mutmut show NAME`.
{}
