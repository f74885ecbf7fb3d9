"""The adversarial input corpus (issue 16, docs/hardening.md): files kept for the regressions
found, and hypothesis strategies that generate the rest. Every case must end in exit 0, or
exit 2 with one line naming the file and the field or line (or the option), with no
traceback and the workspace unchanged.

CI runs a fixed sample (hypothesis derandomized, ``SAMPLE`` examples per strategy);
``make fuzz`` sets REEFCLI_FUZZ_ALL=1 for all of it, then runs atheris on the parsers."""
