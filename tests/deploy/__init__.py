"""The deployment: compose file, Zenoh router logins and access control, several robots."""
