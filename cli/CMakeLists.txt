# cli/: small helpers shared by the command-line tools and the scene validator (standard library
# only, depends on no module): aligned text tables that are also TSV and Markdown, number
# formatting, near-miss suggestions.
add_library(jamscale_cli STATIC cli_support.cpp)
target_include_directories(jamscale_cli PUBLIC .)
add_library(jamscale::cli ALIAS jamscale_cli)
