#!/usr/bin/env bash
# Give every artprof Zenoh login a new random password, in place: the router's users.txt and the
# password line of router.json5 and of each client config beside it. Run it once on the router's
# machine, then copy the client configs a machine needs to that machine (docs/deploy.md).
#
#   bash deploy/zenoh/new-passwords.sh [DIR]      # DIR: the config directory (default: this one)
set -euo pipefail
dir=${1:-$(dirname "$0")}
for user in knowledge perception executor planner operator router; do
  password=$(head -c 24 /dev/urandom | base64 | tr -dc 'A-Za-z0-9' | head -c 24)
  config="$dir/$user.json5"
  [ "$user" = router ] && config="$dir/router.json5"
  grep -q "^$user:" "$dir/users.txt" || { echo "no $user line in $dir/users.txt" >&2; exit 1; }
  [ "$(grep -c 'password: "' "$config")" = 1 ] || { echo "$config: not one password line" >&2; exit 1; }
  sed -i "s|^$user:.*|$user:$password|" "$dir/users.txt"
  sed -i "s|password: \"[^\"]*\"|password: \"$password\"|" "$config"
done
chmod 600 "$dir/users.txt" "$dir"/*.json5
echo "new passwords in $dir (users.txt and every .json5); restart the router and the services"
