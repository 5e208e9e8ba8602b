# skyspec: two commands on a fresh machine: `make demo` and `make test`.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP_MAIN := $(VENV)/.stamp-main
STAMP_DEV := $(VENV)/.stamp-dev
STAMP_BUNDLE := $(VENV)/.stamp-bundle

.PHONY: demo test lint install-desktop bench bench-speech train-translator clean system-deps station screenshots bundle

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

# torch is pinned to the CPU build on local disk: install it first so nothing pulls a CUDA build.
$(STAMP_MAIN): pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q torch==2.13.0
	$(BIN)/pip install -q -e '.[all]'
	touch $@

$(STAMP_DEV): $(STAMP_MAIN)
	$(BIN)/pip install -q -e '.[dev]'
	touch $@

demo: $(STAMP_MAIN)
	$(BIN)/skyspec demo

test: $(STAMP_DEV) system-deps
	QT_QPA_PLATFORM=offscreen $(BIN)/python -m pytest -q

# ruff on everything, mypy on missions/ and planner/ (also part of `make test`)
lint: $(STAMP_DEV)
	$(BIN)/python -m pytest -q tests/test_static.py

bench: $(STAMP_DEV)
	$(BIN)/python -m skyspec.planner.bench --out docs/benchmarks.md

bench-speech: $(STAMP_DEV) system-deps
	nice -n 5 $(BIN)/python -m skyspec.gcs.speech_bench --out docs/benchmarks.md

train-translator: $(STAMP_MAIN)
	nice -n 10 $(BIN)/python -m skyspec.translator.train

clean:
	rm -rf $(VENV) build dist *.egg-info

# The station window (Qt's xcb platform plugin) needs these Debian packages; a fresh machine lacks
# libxcb-cursor0, libxcb-icccm4 and libxcb-keysyms1 (the window aborts, exit 134). xvfb and xauth
# run it without a display (screenshots). Installs only what is missing; `skyspec doctor` checks.
QT_DEBS := libegl1 libgl1 libfontconfig1 libfreetype6 libglib2.0-0 libdbus-1-3 libx11-6 libx11-xcb1 libxcb1 \
	libxcb-cursor0 libxcb-icccm4 libxcb-image0 libxcb-keysyms1 libxcb-randr0 libxcb-render0 libxcb-render-util0 \
	libxcb-shape0 libxcb-shm0 libxcb-sync1 libxcb-util1 libxcb-xfixes0 libxcb-xkb1 libxkbcommon0 libxkbcommon-x11-0 \
	xvfb xauth
# The spoken-mission tests make their audio: espeak-ng speaks, sox converts; PortAudio for the microphone.
SPEECH_DEBS := espeak-ng sox libportaudio2
# Speaker enrollment (skyspec speech enroll): sphinx_fe, pocketsphinx_mdef_convert, bw and mllr_solve.
SPEECH_DEBS += sphinxtrain sphinxbase-utils pocketsphinx
# tests/test_desktop.py validates the station's desktop entry with desktop-file-validate.
PACKAGING_DEBS := desktop-file-utils
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

system-deps:
	@missing=$$(for p in $(QT_DEBS) $(SPEECH_DEBS) $(PACKAGING_DEBS); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
		if command -v apt-get >/dev/null; then \
			$(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $$missing; \
		else echo "skyspec: the station window needs the packages: $$missing"; fi; \
	fi

station: $(STAMP_MAIN) system-deps
	$(BIN)/skyspec station

# The station in the desktop's application menu (freedesktop.org: ~/.local/share/applications and the
# hicolor icon theme). Exec names this checkout's skyspec; `make install-desktop BIN=...` another one.
DESKTOP_DIR ?= $(HOME)/.local/share/applications
ICON_DIR ?= $(HOME)/.local/share/icons/hicolor/scalable/apps
install-desktop:
	@test -x $(BIN)/skyspec || { echo "no $(BIN)/skyspec: run 'make demo' first, or give BIN=the folder of skyspec"; exit 2; }
	install -d $(DESKTOP_DIR) $(ICON_DIR)
	install -m 644 packaging/skyspec-station.svg $(ICON_DIR)/skyspec-station.svg
	sed 's|^Exec=skyspec |Exec=$(abspath $(BIN))/skyspec |' packaging/skyspec-station.desktop \
		> $(DESKTOP_DIR)/skyspec-station.desktop
	update-desktop-database -q $(DESKTOP_DIR) 2>/dev/null || true

screenshots: $(STAMP_DEV) system-deps
	xvfb-run -a -s "-screen 0 1600x1000x24" $(BIN)/python -m skyspec.gcs.window.screenshots docs/screenshots

# The self-contained station (packaging/README.md): dist/skyspec/skyspec runs every verb with no Python installed.
# PyInstaller (the bundle extra) over the wheel's own layout, so the bundle carries exactly the wheel's package
# data. Minutes on 2 shared cores; SKYSPEC_BUNDLE_TRANSLATOR=0 leaves torch and the translator out.
$(STAMP_BUNDLE): $(STAMP_MAIN)
	$(BIN)/pip install -q -e '.[bundle]'
	touch $@

bundle: $(STAMP_BUNDLE)
	rm -rf build/bundle/site
	$(BIN)/pip install -q --no-deps --target build/bundle/site .
	nice -n 10 $(BIN)/pyinstaller --noconfirm --log-level WARN --workpath build/bundle/work --distpath dist \
		packaging/skyspec.spec
	du -sh dist/skyspec
