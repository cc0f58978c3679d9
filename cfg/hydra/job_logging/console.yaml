# Python logging of a train.py job: Hydra's default console handler, without its <run dir>/train.log file, which
# stayed empty (everything train.py shows is printed, not logged); the console output is the run's log.
version: 1
formatters:
  simple:
    format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
handlers:
  console:
    class: logging.StreamHandler
    formatter: simple
    stream: ext://sys.stdout
root:
  level: INFO
  handlers: [console]
disable_existing_loggers: false
