#!/usr/bin/env bash
# Rebuilds three-viewer.min.js, the three.js bundle inlined into report.html by hrc-report.
#
# Pinned inputs: three 0.187.0 (MIT, LICENSE beside this file) and esbuild 0.28.2, from the npm
# registry. entry.js lists the classes the viewer (../viewer.js) uses; esbuild keeps only those
# (tree shaking), minifies, and wraps them as one classic script defining the global HRC_THREE, so
# the report needs neither an importmap nor a module URL.
#
# The one URL-looking string left in three.js, the HTML namespace name passed to
# document.createElementNS, is replaced by document.documentElement.namespaceURI (the same string
# in an HTML page), so the report holds no "http" text at all.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
npm init -y >/dev/null
npm install --no-audit --no-fund --silent three@0.187.0 esbuild@0.28.2
NODE_PATH="$work/node_modules" npx esbuild "$here/entry.js" --bundle --format=iife \
  --global-name=HRC_THREE --minify --legal-comments=eof --target=es2020 --log-level=warning \
  --outfile="$work/out.js"
ns='"http://www.w3.org/1999/xhtml"'
count="$(grep -o "$ns" out.js | wc -l)"
[ "$count" = 1 ] || { echo "expected one HTML namespace string, found $count" >&2; exit 1; }
sed -i "s|$ns|document.documentElement.namespaceURI|" out.js
if grep -Eq 'https?:|//cdn' out.js; then
  echo "the bundle still holds a URL" >&2
  exit 1
fi
cp out.js "$here/three-viewer.min.js"
cp node_modules/three/LICENSE "$here/LICENSE-three.txt"
echo "wrote $here/three-viewer.min.js ($(wc -c <out.js) bytes)"
