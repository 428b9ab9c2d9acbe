add_library(fg_cli STATIC args.cc)
fg_strict(fg_cli)
