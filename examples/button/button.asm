; =====================================================================
; button.asm -- debounced push button with the PORTB change interrupt
;               PIC16F877A, 4 MHz crystal (XT)
;
; Each press of the button on RB4 toggles the LED on RB0 and increments
; the RAM counter `presses`. Releases only re-arm.
;
; Pins
;   RB4 <- push button to ground (active low); the chip's weak pull-up
;          (OPTION_REG.RBPU = 0) holds it high when released
;   RB0 -> LED (pin high = LED on)
;
; Debounce, all in the interrupt handler (the main loop is idle):
;   1. RBIF (any change on RB7:RB4): read PORTB (ends the mismatch), clear
;      RBIF, turn the change interrupt OFF so the bounces that follow are
;      ignored, and start the debounce timer: TMR0 = 0, T0IF = 0, T0IE = 1.
;   2. T0IF, 256 * 64 = 16,384 Tcy = 16.4 ms later (4 MHz: Tcy = 1 us,
;      prescaler 1:64): the contacts have settled. Read RB4 once:
;        low  and the last state was "released" -> a press: count it and
;             toggle the LED;
;        high -> state "released".
;      That single PORTB read also loads the change latch, so the state
;      and the latch always agree: a release right after the press is
;      taken (before the handler has returned) still raises RBIF. Then
;      stop Timer0's interrupt, clear RBIF and turn the change interrupt
;      back on.
;   A pulse on RB4 shorter than the debounce time (a glitch, or a bounce
;   burst that ends released) is therefore not counted. A press is seen
;   16.4 ms after its first edge, plus the interrupt latency.
;
; Context save/restore (W, STATUS, PCLATH) as in DS39582 Example 14-1,
; in the shared RAM 0x70-0x7F.
; =====================================================================

        list    p=16f877a
        #include <p16f877a.inc>
        errorlevel -302         ; "register not in bank 0" (TRISB, OPTION_REG)

        __CONFIG _XT_OSC & _WDT_OFF & _PWRTE_OFF & _BODEN_OFF & _LVP_OFF & _CP_OFF & _CPD_OFF & _DEBUG_OFF & _WRT_OFF

BTN     equ     4               ; RB4: the button (0 = pressed)
LED     equ     0               ; RB0: the LED

; ---------------------------------------------------------------------
; RAM
; ---------------------------------------------------------------------
        cblock  0x70            ; shared bank: context save area
        w_save
        status_save
        pclath_save
        endc

        cblock  0x20            ; bank 0
        presses                 ; debounced presses counted (wraps at 256)
        portb_sh                ; shadow of the PORTB outputs (the LED)
        btn_state               ; bit BTN: last debounced level (1 = released)
        endc

; ---------------------------------------------------------------------
; Vectors
; ---------------------------------------------------------------------
        org     0x0000
        goto    main

        org     0x0004
isr:
        movwf   w_save          ; save W
        swapf   STATUS,w        ; save STATUS without changing it
        clrf    STATUS          ; bank 0
        movwf   status_save
        movf    PCLATH,w
        movwf   pclath_save
        clrf    PCLATH

        ; --- debounce timer expired? (checked first: RBIE is off meanwhile)
        btfss   INTCON,T0IE
        goto    isr_rb
        btfss   INTCON,T0IF
        goto    isr_rb
        bcf     INTCON,T0IE     ; one-shot: Timer0 interrupt off
        bcf     INTCON,T0IF

        ; ONE read of PORTB gives both the settled level and the level the
        ; change latch compares against: a change after this read (even
        ; one in the next few instructions) sets RBIF again.
        movf    PORTB,w         ; settled level; ends the mismatch ...
        bcf     INTCON,RBIF     ; ... so the old change flag can be cleared
        andlw   1<<BTN
        btfss   STATUS,Z
        goto    settled_up      ; RB4 high: released
        ; settled low: a new press only if the last state was released
        btfss   btn_state,BTN
        goto    rearm           ; still the same press
        bcf     btn_state,BTN   ; state: pressed
        incf    presses,f       ; count it
        movlw   1<<LED
        xorwf   portb_sh,f      ; toggle the LED
        movf    portb_sh,w
        movwf   PORTB
        goto    rearm
settled_up:
        bsf     btn_state,BTN   ; state: released
rearm:
        bsf     INTCON,RBIE     ; listen for the next change
        goto    isr_exit

        ; --- a change on RB7:RB4: start debouncing
isr_rb:
        btfss   INTCON,RBIE
        goto    isr_exit
        btfss   INTCON,RBIF
        goto    isr_exit
        movf    PORTB,w         ; read PORTB: ends the mismatch condition ...
        bcf     INTCON,RBIF     ; ... so that RBIF can be cleared
        bcf     INTCON,RBIE     ; ignore the bounces
        clrf    TMR0            ; debounce time from now (clears the prescaler)
        bcf     INTCON,T0IF
        bsf     INTCON,T0IE

isr_exit:
        movf    pclath_save,w
        movwf   PCLATH
        swapf   status_save,w
        movwf   STATUS          ; restores the bank bits and flags
        swapf   w_save,f
        swapf   w_save,w        ; restore W without touching Z
        retfie

; ---------------------------------------------------------------------
; Set-up
; ---------------------------------------------------------------------
main:
        clrf    presses
        clrf    portb_sh        ; LED off
        clrf    PORTB
        movlw   0xFF
        movwf   btn_state       ; button released

        bsf     STATUS,RP0      ; bank 1
        movlw   b'11111110'     ; RB0 output, RB1-RB7 inputs (RB4 = button)
        movwf   TRISB
        ; OPTION_REG: RBPU = 0 (weak pull-ups on), INTEDG = 1, T0CS = 0 (Tcy),
        ; T0SE = 0, PSA = 0 (prescaler to Timer0), PS2:PS0 = 101 (1:64)
        movlw   b'01000101'
        movwf   OPTION_REG
        bcf     STATUS,RP0      ; bank 0

        ; Turning the pull-ups on may itself look like a change on RB4:
        ; read PORTB now to set the change latch, then clear the flag.
        movf    PORTB,w
        bcf     INTCON,RBIF
        movlw   (1<<GIE)|(1<<RBIE)
        movwf   INTCON          ; only the PORTB change interrupt for now

; ---------------------------------------------------------------------
; Main loop: idle; all the work is in the interrupt handler.
; (SLEEP is not used: Timer0 does not run in SLEEP.)
; ---------------------------------------------------------------------
idle:
        goto    idle

        end
