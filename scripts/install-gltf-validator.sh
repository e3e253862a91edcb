#!/bin/sh
# Optional: installs the Khronos glTF validator (npm package gltf-validator) for the baked.glb
# test (tests/radiosity/gltf_writer_test.cpp) and scripts/validate-gltf.js. Needs node and npm
# (Debian: apt-get install nodejs npm). Usage: scripts/install-gltf-validator.sh [DIR]
# DIR defaults to ~/.cache/radbake/gltf-validator, where the test and the script look; another
# DIR is found through RADBAKE_GLTF_VALIDATOR=DIR.
set -eu
dir=${1:-"$HOME/.cache/radbake/gltf-validator"}
mkdir -p "$dir"
npm install --prefix "$dir" --no-audit --no-fund gltf-validator
echo "gltf-validator installed under $dir"
