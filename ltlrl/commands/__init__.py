"""Sub-commands of the ``ltlrl`` console script: each module defines ``register(subparsers)``."""
