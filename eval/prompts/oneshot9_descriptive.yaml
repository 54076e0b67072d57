# Held-out commands that describe the one-shot objects or call them by another name (issue #23).
# Written before any object description or alias existed in lfd, and never used for training:
# `lfd train prompt` evaluates on this file (--heldout), and tests/models/test_prompt_words.py checks
# that no command here is a training sentence.  `unknown`: commands for objects that are NOT
# registered, many of them near misses of registered ones (they must be rejected).
known:
  nut:
    - pass me the hex nut
    - the little hexagonal piece of metal
    - give me the metal ring with a thread inside
    - i need the thing that goes on the end of a bolt
    - grab the small six-sided metal part
    - the nut that fits on a bolt please
    - could you get the threaded hexagon
    - take the tiny metal hexagon with a hole
    - something to fasten onto the bolt
    - bring me the steel nut
    - pick up the hex-shaped fastener with a hole in the middle
  pen:
    - could you get me the ballpoint
    - pass me the biro
    - the thing i write with
    - something to write a note with
    - grab the ink pen
    - i need to sign this, hand me something to write with
    - the writing tool please
    - give me the ballpoint pen
    - take the thing you write on paper with
    - fetch the blue ink writer
    - bring me something to jot this down
  eraser:
    - pass the rubber
    - the thing that removes pencil marks
    - i made a mistake in pencil, give me something to rub it out
    - grab the pencil rubber
    - could you hand me the rubber block
    - something to erase pencil with
    - take the soft block for rubbing out mistakes
    - bring me the india rubber
    - fetch the eraser block
    - the rubber for pencil please
    - i need to get rid of these pencil lines
  screw:
    - pick up the wood screw
    - the small threaded metal pin with a head
    - give me the screw that goes into the wall
    - grab the little pointed fastener with a thread
    - something to fix the shelf into the wood
    - pass me a screw for the hinge
    - take the metal fastener you drive into wood
    - bring me the threaded fastener with a slot in its head
    - could you get the tiny spiral nail
    - the pointy threaded thing, not the tool
    - fetch the phillips head screw
  screwdriver:
    - the tool for turning screws
    - give me the driver
    - i need something to tighten this screw
    - pass me the phillips
    - hand me the flathead
    - grab the tool with the long shaft for screws
    - could you get the turnscrew
    - something to undo these screws with
    - take the tool you use to screw things in
    - bring me the hand tool for driving screws
    - fetch the thing i loosen screws with
  spoon:
    - the thing i stir my coffee with
    - give me the teaspoon
    - something to eat my soup with
    - hand me the tablespoon
    - grab the utensil for stirring
    - pass me the cutlery for cereal
    - i need something to scoop the sugar
    - take the little metal scoop
    - bring me the dessert spoon
    - could you get the thing for eating yogurt
    - fetch the soup spoon
  glue_stick:
    - pass me the glue
    - the stick of paste
    - i need something to stick paper together
    - grab the pritt stick
    - give me the adhesive stick
    - something to glue this photo onto the card
    - hand me the paper glue
    - take the solid glue in a tube
    - bring me the thing for sticking paper
    - could you get the gluestick
    - fetch the craft glue
  usb_stick:
    - hand me the flash drive
    - give me the thumb drive
    - pass the memory stick
    - i need something to copy these files onto
    - grab the pen drive
    - the little storage stick for the computer
    - take the usb drive
    - bring me the thing you plug into the laptop to save files
    - could you get the usb key
    - fetch the memory key
    - the portable storage device please
  lip_corrector:
    - take the correction pen
    - pass me the tipp-ex
    - give me the white-out
    - i wrote the wrong word, hand me something to cover it in white
    - grab the correction fluid
    - the thing that paints over mistakes in ink
    - could you get the correction tape
    - something to white out this typo
    - bring me the liquid paper
    - fetch the corrector
    - hand me the white correction stick
unknown:
  - the tool for hammering nails
  - something to cut paper with
  - the thing i drink my coffee from
  - give me the tool for tightening bolts
  - pass me the pencil
  - grab the marker
  - hand me the highlighter
  - the thing for stapling paper
  - give me the sticky tape
  - i need the ruler
  - something to sharpen my pencil
  - pass me the fork
  - the knife for butter
  - give me the bolt
  - hand me the nail
  - the washer please
  - grab the drill
  - the thing i brush my teeth with
  - give me the memory card reader
  - pass me the phone charger
  - the cable for the laptop
  - bring me the tape measure
  - the wrench please
  - fetch the pliers
  - the glue gun
  - give me the paint brush
  - the tool for cutting wire
  - the chopsticks please
  - something to open this bottle
  - grab the paperclip
  - give me the stapler
  - the thing for drawing straight lines
