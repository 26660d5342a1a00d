#!/usr/bin/env bash
# Make a private certificate authority and the router's TLS certificate, for tls/ endpoints
# (docs/deploy.md, "Encrypt the links with TLS"). The names are how clients reach the router:
# its IP addresses and/or DNS names; a client checks the router's certificate against them.
#
#   bash deploy/zenoh/make-tls-certs.sh DIR NAME...   # e.g. deploy/zenoh/tls 192.168.1.10 robot-a
#
# DIR gets ca.pem (copy it to every client machine), ca-key.pem (keep it on A, offline if you
# can), router.pem and router-key.pem (the router's; never copy them elsewhere).
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 DIR NAME..." >&2; exit 2; }
dir=$1; shift
mkdir -p "$dir"
san=""
for name in "$@"; do
  if [[ $name =~ ^[0-9.]+$ || $name == *:* ]]; then san+="IP:$name,"; else san+="DNS:$name,"; fi
done
san=${san%,}
openssl req -x509 -newkey rsa:3072 -nodes -days 3650 -subj "/CN=artprof zenoh CA" \
  -keyout "$dir/ca-key.pem" -out "$dir/ca.pem" 2>/dev/null
openssl req -newkey rsa:3072 -nodes -subj "/CN=$1" \
  -keyout "$dir/router-key.pem" -out "$dir/router.csr" 2>/dev/null
openssl x509 -req -in "$dir/router.csr" -CA "$dir/ca.pem" -CAkey "$dir/ca-key.pem" \
  -CAcreateserial -days 825 -out "$dir/router.pem" \
  -extfile <(printf 'subjectAltName=%s\nbasicConstraints=CA:FALSE\nextendedKeyUsage=serverAuth\n' "$san") \
  2>/dev/null
rm -f "$dir/router.csr" "$dir/ca.srl"
chmod 600 "$dir/ca-key.pem" "$dir/router-key.pem"
echo "made $dir/ca.pem and $dir/router.pem for $san"
