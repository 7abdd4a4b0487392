# Short commands; each script installs what it needs (see scripts/).
.PHONY: demo test bench lint format fuzz stubs

demo:
	bash scripts/demo.sh

test:
	bash scripts/test.sh

bench:
	bash scripts/bench.sh

lint:
	bash scripts/lint.sh

format:
	bash scripts/lint.sh --fix

# Regenerates python/rangefuse/_core/*.pyi from the freshly built module (commit the result).
stubs:
	bash scripts/stubs.sh

# A long fuzzing campaign of every harness (an hour in all; make fuzz FUZZ_SECONDS=600 for less).
fuzz:
	bash scripts/fuzz.sh $(FUZZ_SECONDS)
