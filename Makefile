# MTM Workbench. Every target runs on Debian's /usr/bin/python3, the interpreter FreeCAD
# is built against (another python3 on PATH may crash FreeCAD's C++ modules).
PYTHON := /usr/bin/python3
SAMPLE := samples/f01_avg_young_female_scan_points.wrl.gz
OUT    := out

# Debian packages the project needs; `make deps` installs whichever are missing.
DEBS := freecad-python3 python3-numpy python3-scipy python3-pytest python3-hypothesis \
        python3-ezdxf python3-matplotlib python3-contourpy python3-shapely python3-flake8 xvfb xauth valentina \
        librecad inkscape python3-cssselect python3-lxml poppler-utils python3-gmsh \
        python3-dask python3-distributed

MOD_DIR := $(HOME)/.local/share/FreeCAD/Mod

.PHONY: deps demo lint test test-fast bench install uninstall clean

deps:
	@missing=$$(for p in $(DEBS); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q '^install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:" $$missing; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing; \
	fi

demo: deps
	$(PYTHON) -m MTMWorkbench info $(SAMPLE)
	$(PYTHON) -m MTMWorkbench measure $(SAMPLE)
	$(PYTHON) -m MTMWorkbench run $(SAMPLE) --scheme all --out $(OUT)

# flake8 at 120 columns (.flake8), before the tests.
lint: deps
	$(PYTHON) -m flake8

test: deps lint
	$(PYTHON) -m pytest -q --durations=40

test-fast: deps
	$(PYTHON) -m pytest -q -m "not gui and not slow"

bench: deps
	@for script in bench/*.py; do echo "== $$script"; $(PYTHON) $$script || exit 1; done

# Every population and shared body, points and scanner mesh, through the whole run against its
# ground truth: tables in $(OUT)/population/, docs/accuracy.md regenerated (about 30 min).
.PHONY: population
population: deps
	$(PYTHON) bench/population.py --doc --out $(OUT)/population

install:
	@mkdir -p $(MOD_DIR)
	ln -sfn $(CURDIR) $(MOD_DIR)/MTMWorkbench
	@echo "linked $(MOD_DIR)/MTMWorkbench -> $(CURDIR); restart FreeCAD"

uninstall:
	rm -f $(MOD_DIR)/MTMWorkbench

clean:
	rm -rf $(OUT) .pytest_cache
