# A coordinator hosting the prior store, and two workers.
# First learn priors into the shared volume:
#   docker compose run --rm coordinator corpus --rooms 2000 --out /var/lib/hyperlayout/corpus
#   docker compose run --rm coordinator learn --corpus /var/lib/hyperlayout/corpus --store /var/lib/hyperlayout/priors
# then: docker compose up --scale worker=2
services:
  coordinator:
    build: {context: .., dockerfile: deploy/Dockerfile}
    image: hyperlayout:latest
    command: ["coordinator", "--listen", "0.0.0.0:7070", "--state", "/var/lib/hyperlayout/state",
              "--store", "/var/lib/hyperlayout/priors"]
    ports: ["7070:7070"]
    volumes: ["hyperlayout:/var/lib/hyperlayout"]
  worker:
    image: hyperlayout:latest
    command: ["worker", "--coordinator", "coordinator:7070"]
    depends_on: [coordinator]
    restart: on-failure
volumes:
  hyperlayout: {}
