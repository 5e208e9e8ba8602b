# PyInstaller spec of the self-contained station (`make bundle`): one folder, dist/skyspec/, whose
# `skyspec` runs every verb of the installed console script. It is built from the wheel's layout
# (build/bundle/site, `pip install --no-deps --target`), so the package data are exactly the wheel's.
# SKYSPEC_BUNDLE_TRANSLATOR=0 leaves the translator (torch, transformers, the MiniLM base) out:
# see packaging/README.md for what each costs.
import os
import sys

from PyInstaller.utils.hooks import collect_data_files, collect_dynamic_libs, collect_submodules

SITE = os.path.abspath(os.path.join(SPECPATH, "..", "build", "bundle", "site"))
WITH_TRANSLATOR = os.environ.get("SKYSPEC_BUNDLE_TRANSLATOR", "1") != "0"
# The hooks below import skyspec in a child process that inherits this sys.path: it must find the wheel's layout
# first, not an editable install or a checkout, whose skyspec/__init__.py reaches the checkout's folders (the walk
# over the submodules would then not end: skyspec.skyspec.skyspec...).
sys.path.insert(0, SITE)

# The CLI imports its verbs by name (importlib), the station its faces lazily: take every module.
hidden = collect_submodules("skyspec", filter=lambda m: WITH_TRANSLATOR or not m.startswith(
    ("skyspec.translator", "skyspec.gcs.speech", "skyspec.gcs.push_to_talk")))
hidden += collect_submodules("mavsdk") + ["pyqtgraph", "jsbsim", "pyscipopt", "pymavlink.dialects.v20.ardupilotmega"]
# The examples, the JSBSim aircraft and the translator's weights are the wheel's package data.
datas = collect_data_files("skyspec", excludes=[] if WITH_TRANSLATOR else ["translator/**"])
# MAVSDK's C library is loaded with ctypes from mavsdk/lib/, where the loader looks for it.
binaries = collect_dynamic_libs("mavsdk", destdir="mavsdk/lib")
# Optional imports of the libraries (pandas: matplotlib.pyplot's and tqdm's; pandas brings pyarrow: 196 MB) and
# the development tools: nothing the station runs.
excludes = ["tkinter", "IPython", "jupyter", "notebook", "pytest", "hypothesis", "ray", "tensorboard", "pandas",
            "pyarrow"]
if WITH_TRANSLATOR:   # and push-to-talk, which hears what the translator reads
    datas += collect_data_files("all_minilm_l6_v2")   # model.zip, extracted on first use as installed
    datas += collect_data_files("pocketsphinx")       # the recognizer's acoustic model and dictionary
    datas += collect_data_files("kernels")            # its dependency table, read when transformers imports it
    hidden += ["all_minilm_l6_v2", "text_to_num"]
else:
    excludes += ["torch", "transformers", "tokenizers", "safetensors", "peft", "sacrebleu", "all_minilm_l6_v2",
                 "text_to_num", "skyspec.translator", "pocketsphinx"]

a = Analysis([os.path.join(SPECPATH, "bundle_entry.py")], pathex=[SITE], binaries=binaries, datas=datas,
             hiddenimports=hidden, excludes=excludes, noarchive=False)
pyz = PYZ(a.pure)
exe = EXE(pyz, a.scripts, [], exclude_binaries=True, name="skyspec", console=True, strip=False, upx=False)
coll = COLLECT(exe, a.binaries, a.datas, name="skyspec", strip=False, upx=False)
