# openapi-python-client's configuration: the package's name, and no formatter run afterwards
# (ruff is not installed; the client is generated for the test and thrown away).
project_name_override: exofit-client
package_name_override: exofit_client
post_hooks: []
