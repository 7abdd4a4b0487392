# Short commands; each script installs what it needs (see scripts/).
.PHONY: demo test bench lint format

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
