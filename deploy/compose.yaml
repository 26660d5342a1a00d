# artprof on one Docker host: a Zenoh router (with its REST plugin, user/password logins and the
# access control of deploy/zenoh/router.json5) and the four services, one container each.
#
#   docker compose -f deploy/compose.yaml up --build -d
#   curl 'http://localhost:8000/artprof/knowledge/instances?class=Fruit'
#
# Settings (environment or an .env file beside this file):
#   ARTPROF_PREFIX  key prefix of this robot (default artprof; a second robot: artprof/robot2)
#   ARTPROF_SCENE   built-in executor scene 1..4 (default 1)
#   ZENOH_PORT      host port of the router (default 7447); REST_PORT (default 8000, localhost only)
# docs/deploy.md shows a second machine joining this router and a second robot.
name: artprof

x-artprof-service: &artprof-service
  image: artprof:latest
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  depends_on:
    - router
  # A client that finds no router exits; it is started again until the router is up.
  restart: unless-stopped
  volumes:
    # The logins as they are now (deploy/zenoh/new-passwords.sh), not as the image was built.
    - ./zenoh:/artprof/deploy/zenoh:ro

services:
  router:
    # zenohd with the REST plugin linked in; keep it on the Zenoh release of eclipse-zenoh in
    # pyproject.toml (1.10.x).
    image: eclipse/zenoh:1.10.1
    # The config names users.txt relative to this directory, as zenohd on a bare machine started
    # from the repository root does.
    working_dir: /artprof
    volumes:
      - ./zenoh:/artprof/deploy/zenoh:ro
    # The image's entrypoint passes these to zenohd. In a container the REST plugin must listen
    # on every interface to be published; the host side below is bound to localhost instead.
    command: ["-c", "/artprof/deploy/zenoh/router.json5", "--rest-http-port", "8000"]
    ports:
      - "${ZENOH_PORT:-7447}:7447"
      - "127.0.0.1:${REST_PORT:-8000}:8000"
    restart: unless-stopped

  knowledge:
    <<: *artprof-service
    command:
      - python
      - -m
      - services.knowledge
      - --connect
      - tcp/router:7447
      - --config
      - deploy/zenoh/knowledge.json5
      - --prefix
      - ${ARTPROF_PREFIX:-artprof}
    volumes:
      - ./zenoh:/artprof/deploy/zenoh:ro
      # The ABox journal: what the robot perceived survives a restart of the container.
      - knowledge-state:/var/lib/artprof

  perception:
    <<: *artprof-service
    command:
      - python
      - -m
      - services.perception
      - --connect
      - tcp/router:7447
      - --config
      - deploy/zenoh/perception.json5
      - --prefix
      - ${ARTPROF_PREFIX:-artprof}

  executor:
    <<: *artprof-service
    command:
      - python
      - -m
      - services.executor
      - --connect
      - tcp/router:7447
      - --config
      - deploy/zenoh/executor.json5
      - --prefix
      - ${ARTPROF_PREFIX:-artprof}
      - --scene
      - ${ARTPROF_SCENE:-1}

  planner:
    <<: *artprof-service
    command:
      - python
      - -m
      - services.planner
      - --connect
      - tcp/router:7447
      - --config
      - deploy/zenoh/planner.json5
      - --prefix
      - ${ARTPROF_PREFIX:-artprof}

volumes:
  knowledge-state:
