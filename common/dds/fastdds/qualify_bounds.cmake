# Works around fastddsgen 2.3.0: the out-of-line member definitions it writes in fg_msgs.cxx name
# an IDL constant bound unqualified (fixed_string<MAX_TEXT>) outside namespace fg::msg, which does
# not compile. Qualifies those bounds in place. Run as: cmake -DFILE=<fg_msgs.cxx> -P qualify_bounds.cmake
file(READ ${FILE} text)
string(REPLACE "fixed_string<MAX_" "fixed_string<fg::msg::MAX_" text "${text}")
file(WRITE ${FILE} "${text}")
