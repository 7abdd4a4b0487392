# Short commands; each script installs what it needs (see scripts/).
.PHONY: demo test bench lint format fuzz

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

# A long fuzzing campaign of every harness (an hour in all; make fuzz FUZZ_SECONDS=600 for less).
fuzz:
	bash scripts/fuzz.sh $(FUZZ_SECONDS)
