#!/bin/bash
# A throwaway PostgreSQL server (Debian's `postgresql` package) for a shared Optuna study.
#
#   benchmarks/tuning/postgres.sh start [DIR]   # installs the package if missing, prints the storage URL
#   benchmarks/tuning/postgres.sh stop  [DIR]
#
# The server listens on 127.0.0.1:${PGPORT:-5433} with trust authentication for the role `optuna` and keeps its
# data in DIR (default /tmp/sb3_pgx_postgres). Python needs a driver: pip install "sb3-pgx[postgres]".
set -euo pipefail
ACTION=${1:?usage: $0 start|stop [DIR]}
DIR=${2:-/tmp/sb3_pgx_postgres}
PORT=${PGPORT:-5433}

pg_bin() { ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n 1; }
if [ -z "$(pg_bin)" ]; then
  echo "installing Debian's postgresql package" >&2
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq postgresql >/dev/null
fi
BIN=$(pg_bin)
# the server refuses to run as root: use the `postgres` account the Debian package creates
as_owner() { if [ "$(id -u)" = 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi; }

case "$ACTION" in
  start)
    if [ ! -f "$DIR/PG_VERSION" ]; then
      mkdir -p "$DIR"
      [ "$(id -u)" = 0 ] && chown postgres "$DIR"
      as_owner "$BIN/initdb" -D "$DIR" -A trust -U optuna >/dev/null
    fi
    if ! as_owner "$BIN/pg_ctl" -D "$DIR" status >/dev/null 2>&1; then
      as_owner "$BIN/pg_ctl" -D "$DIR" -o "-p $PORT -k $DIR -c listen_addresses=127.0.0.1" -l "$DIR/server.log" -w start >/dev/null
    fi
    "$BIN/psql" -h 127.0.0.1 -p "$PORT" -U optuna -d postgres -tAc "SELECT 1 FROM pg_database WHERE datname='optuna'" | grep -q 1 \
      || "$BIN/createdb" -h 127.0.0.1 -p "$PORT" -U optuna optuna
    echo "postgresql+psycopg://optuna@127.0.0.1:$PORT/optuna"
    ;;
  stop)
    as_owner "$BIN/pg_ctl" -D "$DIR" -m fast -w stop >/dev/null
    ;;
  *)
    echo "usage: $0 start|stop [DIR]" >&2
    exit 2
    ;;
esac
