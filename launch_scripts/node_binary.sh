#!/usr/bin/env bash
# node_binary.sh: prints the path of the blade_node binary (binary.sh blade_node; BLADE_NODE=PATH
# gives it).
exec "$(dirname "$0")/binary.sh" blade_node
