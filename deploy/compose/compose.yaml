# harbour as a compose deployment (docs/deploy.md, "Compose profiles"). Every service runs the
# harbour image on the host network (DDS discovery between containers on one host, and no bridge
# network), with the deployment's Cyclone DDS configuration mounted from deploy/dds and the log
# and the models in named volumes. Profiles:
#
#   sim        plant, wave provider, logger, pilot, and a one-shot campaign job that drives them
#              (`harbour campaign --attach`) and exits
#   dashboard  adds the dashboard (http://127.0.0.1:8080) and the ANN controller and pilot in
#              shadow; with sim: `--profile sim --profile dashboard`
#   gnss       a boat: harbour-nav from a receiver (HARBOUR_NMEA, e.g. tcp://192.0.2.10:10110 or
#              serial:/dev/ttyUSB0?baud=38400), the ANN controller, the logger — no plant
#   hil        the plant as a simulated receiver, gpsd reading it, harbour-nav reading gpsd, the
#              ANN controller, the logger
#   train      a one-shot trainer job: the logged runs → /models/calm.json, published to running
#              controllers as a ModelUpdate
#
#   docker-compose -f deploy/compose/compose.yaml --profile sim up        (or docker compose …)
#   docker-compose -f deploy/compose/compose.yaml --profile sim down
#
# Settings (environment or .env beside this file): HARBOUR_IMAGE (localhost/harbour:latest),
# HARBOUR_DOMAIN (42), HARBOUR_DDS (cyclonedds-loopback.xml: a file of deploy/dds),
# HARBOUR_CONDITIONS (calm), HARBOUR_HEADINGS (the scenario's), HARBOUR_MODEL (calm.json in the
# models volume), HARBOUR_NMEA, HARBOUR_HTTP (127.0.0.1:8080). DDS-Security: HARBOUR_SECURITY_DIR
# (the host directory `harbour security init` made, readable by uid 10001) and
# HARBOUR_SECURITY=/etc/harbour/security (where it is mounted): every service then joins as its
# role, the one-shot jobs as operator.
version: "3.9"

x-harbour: &harbour
  image: ${HARBOUR_IMAGE:-localhost/harbour:latest}
  network_mode: host
  environment:
    CYCLONEDDS_URI: file:///etc/harbour/dds/${HARBOUR_DDS:-cyclonedds-loopback.xml}
    HARBOUR_SECURITY: ${HARBOUR_SECURITY:-}
  volumes:
    - ../dds:/etc/harbour/dds:ro
    - ${HARBOUR_SECURITY_DIR:-../dds}:/etc/harbour/security:ro
    - harbour-log:/data
    - harbour-models:/models

services:
  logger:
    <<: *harbour
    profiles: [sim, dashboard, gnss, hil]
    command: [harbour-logger, --domain, "${HARBOUR_DOMAIN:-42}", --db, /data/harbour.db]
    restart: on-failure
    healthcheck:
      test: [CMD, harbour, status, --domain, "${HARBOUR_DOMAIN:-42}", --expect, logger, --timeout, "5"]
      interval: 15s
      timeout: 10s
      retries: 3

  plant:
    <<: *harbour
    profiles: [sim]
    command: [harbour-plant, --domain, "${HARBOUR_DOMAIN:-42}", --wait-for, logger]
    restart: on-failure
    healthcheck:
      test: [CMD, harbour, status, --domain, "${HARBOUR_DOMAIN:-42}", --expect, plant, --timeout, "5"]
      interval: 15s
      timeout: 10s
      retries: 3

  wave:
    <<: *harbour
    profiles: [sim]
    command: [harbour-wave, --domain, "${HARBOUR_DOMAIN:-42}"]
    restart: on-failure
    healthcheck:
      test: [CMD, harbour, status, --domain, "${HARBOUR_DOMAIN:-42}", --expect, wave, --timeout, "5"]
      interval: 15s
      timeout: 10s
      retries: 3

  pilot:
    <<: *harbour
    profiles: [sim]
    command: [harbour-pilot, --domain, "${HARBOUR_DOMAIN:-42}"]
    restart: on-failure
    healthcheck:
      test: [CMD, harbour, status, --domain, "${HARBOUR_DOMAIN:-42}", --expect, pilot, --timeout, "5"]
      interval: 15s
      timeout: 10s
      retries: 3

  # One-shot: drives the processes above once they have announced themselves, then exits with
  # the campaign's status (0: every run docked and logged complete).
  campaign:
    <<: *harbour
    profiles: [sim]
    environment:
      CYCLONEDDS_URI: file:///etc/harbour/dds/${HARBOUR_DDS:-cyclonedds-loopback.xml}
      HARBOUR_SECURITY: ${HARBOUR_SECURITY:-}
      HARBOUR_CONDITIONS: ${HARBOUR_CONDITIONS:-calm}
      HARBOUR_HEADINGS: ${HARBOUR_HEADINGS:-}
    # The shell (not compose) expands $$…: --headings only when HARBOUR_HEADINGS is set.
    entrypoint: [sh, -c]
    command:
      - >-
        exec harbour campaign --attach --domain "${HARBOUR_DOMAIN:-42}" --db /data/harbour.db
        --conditions "$$HARBOUR_CONDITIONS" $${HARBOUR_HEADINGS:+--headings "$$HARBOUR_HEADINGS"}
    restart: "no"
    depends_on: [logger, plant, wave, pilot]

  dashboard:
    <<: *harbour
    profiles: [dashboard]
    command: [harbour-dashboard, --domain, "${HARBOUR_DOMAIN:-42}", --http, "${HARBOUR_HTTP:-127.0.0.1:8080}", --db, /data/harbour.db]
    restart: on-failure
    healthcheck:
      test: [CMD, harbour, status, --domain, "${HARBOUR_DOMAIN:-42}", --expect, dashboard, --timeout, "5"]
      interval: 15s
      timeout: 10s
      retries: 3

  shadow-controller:
    <<: *harbour
    profiles: [dashboard]
    command: [harbour-controller, --domain, "${HARBOUR_DOMAIN:-42}", --shadow, --name, controller-shadow]
    restart: on-failure
    healthcheck:
      test: [CMD, harbour, status, --domain, "${HARBOUR_DOMAIN:-42}", --expect, controller-shadow, --timeout, "5"]
      interval: 15s
      timeout: 10s
      retries: 3

  shadow-pilot:
    <<: *harbour
    profiles: [dashboard]
    command: [harbour-pilot, --domain, "${HARBOUR_DOMAIN:-42}", --shadow, --name, pilot-shadow]
    restart: on-failure
    healthcheck:
      test: [CMD, harbour, status, --domain, "${HARBOUR_DOMAIN:-42}", --expect, pilot-shadow, --timeout, "5"]
      interval: 15s
      timeout: 10s
      retries: 3

  nav:
    <<: *harbour
    profiles: [gnss]
    command: [harbour-nav, --domain, "${HARBOUR_DOMAIN:-42}", --nmea, "${HARBOUR_NMEA:-tcp://127.0.0.1:10110}", --harbour, /usr/share/harbour/harbours/example.toml]
    restart: on-failure
    healthcheck:
      test: [CMD, harbour, status, --domain, "${HARBOUR_DOMAIN:-42}", --expect, nav, --timeout, "5"]
      interval: 15s
      timeout: 10s
      retries: 3

  # Flies /models/$HARBOUR_MODEL when the volume holds it; otherwise it starts without a network
  # (rpm 0) until the train job publishes one.
  controller:
    <<: *harbour
    profiles: [gnss, hil]
    environment:
      CYCLONEDDS_URI: file:///etc/harbour/dds/${HARBOUR_DDS:-cyclonedds-loopback.xml}
      HARBOUR_SECURITY: ${HARBOUR_SECURITY:-}
      HARBOUR_MODEL: ${HARBOUR_MODEL:-calm.json}
    entrypoint: [sh, -c]
    command:
      - >-
        m=/models/$$HARBOUR_MODEL; if [ -f "$$m" ]; then set -- --model "$$m"; fi;
        exec harbour-controller --domain "${HARBOUR_DOMAIN:-42}" "$$@"
    restart: on-failure
    healthcheck:
      test: [CMD, harbour, status, --domain, "${HARBOUR_DOMAIN:-42}", --expect, controller, --timeout, "5"]
      interval: 15s
      timeout: 10s
      retries: 3

  plant-hil:
    <<: *harbour
    profiles: [hil]
    command: [harbour-plant, --domain, "${HARBOUR_DOMAIN:-42}", --nmea-out, "tcp://127.0.0.1:10111", --harbour, /usr/share/harbour/harbours/example.toml, --fix-rate, "10", --heading-rate, "10"]
    restart: on-failure
    healthcheck:
      test: [CMD, harbour, status, --domain, "${HARBOUR_DOMAIN:-42}", --expect, plant, --timeout, "5"]
      interval: 15s
      timeout: 10s
      retries: 3

  gpsd:
    <<: *harbour
    profiles: [hil]
    command: [gpsd, -N, -n, -b, -S, "2947", "tcp://127.0.0.1:10111"]
    restart: on-failure
    # gpsd answers on its port (the image has python3, not gpsd's clients).
    healthcheck:
      test: [CMD, python3, -c, "import socket; socket.create_connection(('127.0.0.1', 2947), 2).close()"]
      interval: 15s
      timeout: 10s
      retries: 3
    depends_on: [plant-hil]

  nav-hil:
    <<: *harbour
    profiles: [hil]
    command: [harbour-nav, --domain, "${HARBOUR_DOMAIN:-42}", --gpsd, "127.0.0.1:2947", --harbour, /usr/share/harbour/harbours/example.toml, --name, nav]
    restart: on-failure
    healthcheck:
      test: [CMD, harbour, status, --domain, "${HARBOUR_DOMAIN:-42}", --expect, nav, --timeout, "5"]
      interval: 15s
      timeout: 10s
      retries: 3
    depends_on: [gpsd]

  # One-shot: trains on what the log holds and publishes the model to running controllers.
  # HARBOUR_TRAIN_FLAGS: more `harbour train` flags (e.g. "--epochs 1000 --seed 1"). It exits 0
  # once a running controller has taken the model (1 when none did; the file is written anyway).
  train:
    <<: *harbour
    profiles: [train]
    environment:
      CYCLONEDDS_URI: file:///etc/harbour/dds/${HARBOUR_DDS:-cyclonedds-loopback.xml}
      HARBOUR_SECURITY: ${HARBOUR_SECURITY:-}
      HARBOUR_MODEL: ${HARBOUR_MODEL:-calm.json}
      HARBOUR_TRAIN_FLAGS: ${HARBOUR_TRAIN_FLAGS:-}
    entrypoint: [sh, -c]
    command:
      - >-
        exec harbour train --db /data/harbour.db --condition calm --out "/models/$$HARBOUR_MODEL"
        --publish --domain "${HARBOUR_DOMAIN:-42}" $$HARBOUR_TRAIN_FLAGS
    restart: "no"

volumes:
  harbour-log:
  harbour-models:
