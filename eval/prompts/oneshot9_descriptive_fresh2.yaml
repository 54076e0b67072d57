# A third held-out set of descriptive and alias commands for the one-shot objects (issue #23),
# written on 2026-12-25 before that day's experiments with the prompt classifier (compound outliers
# such as "glue gun", ensembles of heads, more mined words: none gained on the development sets
# then, none was adopted before its use), and used once, for the reported numbers; from then a
# development set (the compounds were adopted afterwards, tuned on it and the other three).  Its
# author knew of the compound idea, so a few unknowns are such compounds ("pen holder", "usb
# cable").  By then oneshot9_descriptive_fresh.yaml's errors had been read, so that file became a
# development set like the other two.  Never trained on: `lfd train prompt` leaves any training
# sentence equal to one of these out.  `unknown`: objects that are NOT registered, many of them
# near misses of registered ones (they must be rejected).
known:
  nut:
    - pass me the hex nut off the bench
    - i need a nut to go on this bolt
    - the little six-sided piece of metal
    - could you grab me a steel nut
    - hand over the threaded nut
    - the hexagon nut, please
    - give me the thing that screws onto a bolt
    - fetch a metal nut for the bolt
    - i want the nut
    - bring the hexagonal fastener over here
  pen:
    - can i borrow a pen
    - pass me the ballpoint
    - i need something to write a note with
    - hand me that biro
    - the ink pen, please
    - give me a pen so i can sign
    - fetch the rollerball pen
    - grab something to jot with
    - bring me the ballpoint pen
    - something for writing down a phone number
  eraser:
    - pass me the eraser
    - i made a mistake in pencil, hand me the rubber
    - give me something to rub this out
    - the pencil eraser, please
    - grab the india rubber
    - can i have the rubber eraser
    - fetch the thing that removes pencil
    - bring the eraser over
    - i need to erase a pencil drawing
    - hand me the little rubber
  screw:
    - pass me a screw
    - i need a wood screw for this shelf
    - hand me the machine screw
    - the phillips screw, please
    - give me one of the slotted screws
    - grab the tiny metal screw
    - fetch a screw to hold this hinge
    - bring me a threaded fastener with a pointed tip
    - can i have a screw, not the tool
    - the screw with the cross in its head
  screwdriver:
    - pass me the screwdriver
    - i need to tighten this screw, hand me the tool
    - give me the flathead
    - grab the phillips screwdriver
    - the driver, please
    - fetch the flat screwdriver
    - bring me something to undo these screws
    - can i have the screw driver
    - hand me the tool for screwing things in
    - the screwdriver with the long shaft
  spoon:
    - pass me a spoon
    - i need a teaspoon for my coffee
    - hand me the soup spoon
    - give me something to eat this yogurt with
    - the tablespoon, please
    - grab the dessert spoon
    - fetch a spoon to stir the sugar in
    - bring me the metal spoon
    - can i have the spoon
    - something to scoop up the soup with
  glue_stick:
    - pass me the glue stick
    - i need to glue this picture into my book
    - hand me the pritt stick
    - give me the gluestick
    - the paper glue, please
    - grab the adhesive stick
    - fetch something to stick these sheets together
    - bring me the glue
    - can i have the stick of glue
    - the twist-up tube of glue
  usb_stick:
    - pass me the usb stick
    - i need to copy these files to a flash drive
    - hand me the thumb drive
    - give me that memory stick
    - the usb key, please
    - grab that pen drive
    - fetch the usb drive
    - bring me something to carry my files on
    - can i have the usb flash drive
    - the little storage stick for the laptop
  lip_corrector:
    - pass me the correction pen
    - i wrote the wrong word, hand me the white-out
    - give me the tipp-ex
    - the correction fluid, please
    - grab the liquid paper
    - fetch me the corrector
    - bring the correction tape over
    - can i have something to white out this mistake
    - hand me the pen that paints over ink
    - the little bottle of white correction stuff
unknown:
  - pass me a pencil
  - hand me the highlighter pen
  - give me the pen holder
  - grab the notebook
  - the sticky notes, please
  - can i have the staple remover
  - fetch the paper shredder
  - bring me the ink cartridge
  - i need the sellotape
  - hand me the envelope
  - give me the ruler
  - the calculator, please
  - pass me the allen wrench
  - grab the bolt cutters
  - fetch the nail gun
  - the hacksaw, please
  - hand me a rivet
  - hand me the nutcracker
  - bring me the measuring tape
  - something to drill a hole with
  - pass me a fork
  - grab the spatula
  - the soup bowl, please
  - hand me the teapot
  - give me a napkin
  - something to cut my steak with
  - fetch the sd card
  - pass me the usb cable
  - the external hard drive, please
  - grab the laptop charger
  - hand me the headphones
  - the lip balm, please
  - give me the nail file
  - something to brush my hair with
  - bring me the keys
  - pass me the wallet
  - give me a postage stamp
  - the thing for sealing envelopes
  - give me the thing that punches holes in paper
  - something to light the candle with
